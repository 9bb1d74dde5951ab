// mahd (Mueller's mesh-based adaptive hierarchical decomposition): each unit's weight is
// spread evenly over the cells of a fine mesh its box covers, a summed-area table gives
// the weight of any cell rectangle, and each region is cut at the mesh line where the
// two sides best match the ratio.
#include <algorithm>
#include <cmath>

#include "partition/bisection.hpp"

namespace sb::detail {
namespace {

class MahdPartitioner final : public BisectionPartitioner {
 public:
  const char* name() const override { return "mahd"; }

 protected:
  void beginFrame(const std::vector<ScreenInterval>& intervals) override { buildTable(intervals); }

  uint32_t chooseCut(const CutProblem& p, const std::vector<ScreenInterval>&) override {
    const uint32_t cell = cell_;
    const Rect& r = p.region;
    // Region in cells (inclusive-exclusive), the cut candidates are its inner mesh lines.
    const uint32_t c0 = r.x / cell, c1 = (r.x + r.width + cell - 1) / cell;
    const uint32_t r0 = r.y / cell, r1 = (r.y + r.height + cell - 1) / cell;
    const double total = sum(c0, r0, c1, r1);
    if (total <= 0.0) return proportionalCut(p);
    const double want = double(p.leftWeight) / double(p.leftWeight + p.rightWeight);
    uint32_t best = proportionalCut(p);
    double bestError = 2.0;
    const uint32_t origin = p.alongX ? r.x : r.y;
    for (uint32_t line = (p.alongX ? c0 : r0) + 1; line < (p.alongX ? c1 : r1); ++line) {
      const uint32_t pixel = line * cell;
      if (pixel <= origin) continue;
      const uint32_t c = pixel - origin;
      if (c < p.minCut || c > p.maxCut) continue;
      const double left = p.alongX ? sum(c0, r0, line, r1) : sum(c0, r0, c1, line);
      const double error = std::abs(left / total - want);
      if (error < bestError) {
        best = c;
        bestError = error;
      }
    }
    return best;
  }

 private:
  void buildTable(const std::vector<ScreenInterval>& intervals) {
    cell_ = std::max(1u, request_->options.meshCell);
    cols_ = (request_->frameWidth + cell_ - 1) / cell_;
    rows_ = (request_->frameHeight + cell_ - 1) / cell_;
    std::vector<double> mesh(size_t{cols_} * rows_, 0.0);
    for (const ScreenInterval& s : intervals) {
      const uint32_t x0 = s.x0 / cell_, x1 = s.x1 / cell_, y0 = s.y0 / cell_, y1 = s.y1 / cell_;
      const double share = double(s.weight) / (double(x1 - x0 + 1) * double(y1 - y0 + 1));
      for (uint32_t y = y0; y <= y1; ++y)
        for (uint32_t x = x0; x <= x1; ++x) mesh[size_t{y} * cols_ + x] += share;
    }
    table_.assign(size_t{cols_ + 1} * (rows_ + 1), 0.0);  // summed-area table
    for (uint32_t y = 0; y < rows_; ++y)
      for (uint32_t x = 0; x < cols_; ++x)
        at(x + 1, y + 1) = mesh[size_t{y} * cols_ + x] + at(x, y + 1) + at(x + 1, y) - at(x, y);
  }
  double& at(uint32_t x, uint32_t y) { return table_[size_t{y} * (cols_ + 1) + x]; }
  // Weight of cells [x0, x1) x [y0, y1).
  double sum(uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) {
    x1 = std::min(x1, cols_);
    y1 = std::min(y1, rows_);
    return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
  }

  uint32_t cell_ = 8, cols_ = 0, rows_ = 0;
  std::vector<double> table_;
};

}  // namespace

std::unique_ptr<Partitioner> makeMahdPartitioner() { return std::make_unique<MahdPartitioner>(); }

}  // namespace sb::detail
