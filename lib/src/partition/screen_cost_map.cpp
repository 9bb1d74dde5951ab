#include "sortboth/screen_cost_map.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sortboth/error.hpp"

namespace sb {
namespace {

constexpr float kMinFactor = 1.0f / 16.0f, kMaxFactor = 16.0f;

}  // namespace

ScreenCostMap::ScreenCostMap(uint32_t frameWidth, uint32_t frameHeight, uint32_t cellPixels)
    : width_(frameWidth), height_(frameHeight), cell_(cellPixels) {
  if (frameWidth == 0 || frameHeight == 0) throw Error(ErrorCode::InvalidArgument, "screen cost map: empty frame");
  if (cellPixels == 0) throw Error(ErrorCode::InvalidArgument, "screen cost map: cells must be at least 1 pixel");
  columns_ = (frameWidth + cellPixels - 1) / cellPixels;
  rows_ = (frameHeight + cellPixels - 1) / cellPixels;
  reset();
}

void ScreenCostMap::reset() { factors_.assign(size_t{columns_} * rows_, 1.0f); }

float ScreenCostMap::factorAt(uint32_t x, uint32_t y) const {
  const uint32_t column = std::min(x / cell_, columns_ - 1), row = std::min(y / cell_, rows_ - 1);
  return factors_[size_t{row} * columns_ + column];
}

void ScreenCostMap::learn(const std::vector<std::vector<Rect>>& regions, const std::vector<double>& estimated,
                          const std::vector<double>& measured, double gain) {
  if (regions.size() != estimated.size() || regions.size() != measured.size()) {
    throw Error(ErrorCode::InvalidArgument, "screen cost map: " + std::to_string(regions.size()) + " regions, " +
                                                std::to_string(estimated.size()) + " estimates and " +
                                                std::to_string(measured.size()) + " measurements");
  }
  double estimatedSum = 0, measuredSum = 0;
  for (size_t j = 0; j < regions.size(); ++j) {
    if (!std::isfinite(estimated[j]) || !std::isfinite(measured[j]) || estimated[j] < 0 || measured[j] < 0) {
      throw Error(ErrorCode::InvalidArgument,
                  "screen cost map: region " + std::to_string(j) + " has a negative or non-finite value");
    }
    if (estimated[j] > 0 && measured[j] > 0) {
      estimatedSum += estimated[j];
      measuredSum += measured[j];
    }
  }
  if (!(estimatedSum > 0 && measuredSum > 0)) return;
  const double frameRate = measuredSum / estimatedSum;  // ms per cost unit over the frame
  for (size_t j = 0; j < regions.size(); ++j) {
    if (!(estimated[j] > 0 && measured[j] > 0)) continue;
    const auto step = static_cast<float>(std::pow(measured[j] / estimated[j] / frameRate, gain));
    // Cells whose centre (of the part inside the frame) lies in the region; regions are
    // disjoint, so each cell moves once. A region too small to hold a centre moves the
    // cell under its own centre instead.
    for (const Rect& r : regions[j]) {
      bool moved = false;
      const uint32_t c0 = r.x / cell_, c1 = std::min(columns_, (r.x + r.width + cell_ - 1) / cell_);
      const uint32_t r0 = r.y / cell_, r1 = std::min(rows_, (r.y + r.height + cell_ - 1) / cell_);
      for (uint32_t row = r0; row < r1; ++row) {
        const uint32_t cy = (row * cell_ + std::min((row + 1) * cell_, height_)) / 2;
        if (cy < r.y || cy >= r.y + r.height) continue;
        for (uint32_t column = c0; column < c1; ++column) {
          const uint32_t cx = (column * cell_ + std::min((column + 1) * cell_, width_)) / 2;
          if (cx < r.x || cx >= r.x + r.width) continue;
          float& f = factors_[size_t{row} * columns_ + column];
          f = std::clamp(f * step, kMinFactor, kMaxFactor);
          moved = true;
        }
      }
      if (!moved && !r.empty()) {
        const uint32_t column = std::min((r.x + r.width / 2) / cell_, columns_ - 1),
                       row = std::min((r.y + r.height / 2) / cell_, rows_ - 1);
        float& f = factors_[size_t{row} * columns_ + column];
        f = std::clamp(f * step, kMinFactor, kMaxFactor);
      }
    }
  }
}

void ScreenCostMap::learn(const Partition& partition, const std::vector<double>& measured, double gain) {
  std::vector<std::vector<Rect>> regions;
  std::vector<double> estimated;
  for (const NodeWork& node : partition.nodes) {
    regions.push_back(node.rects);
    estimated.push_back(node.cost);
  }
  learn(regions, estimated, measured, gain);
}

}  // namespace sb
