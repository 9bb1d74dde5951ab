// serial: every layer goes to the gather rank (rank 0 without one), which composites
// them all, back to front. The baseline the parallel schedules must beat.
#include "composite/layer_rows.hpp"

namespace sb::detail {
namespace {

constexpr int kLayerTag = 100;

class SerialSchedule final : public CompositingSchedule {
 public:
  const char* name() const override { return "serial"; }

 protected:
  CompositeResult compose(Transport& t, const CompositeJob& job, const std::vector<int>& order) override {
    const Image& layer = *job.layer;
    const int root = job.gatherRank >= 0 ? job.gatherRank : 0;
    CompositeResult result;
    if (t.rank() != root) {
      sendRows(t, root, kLayerTag, layer, 0, layer.height(), job.mode, job.sparse);
      return result;
    }
    const int n = t.size();
    std::vector<Image> layers(static_cast<size_t>(n));
    for (int p = 0; p < n; ++p) {
      const int r = order[size_t(p)];
      layers[size_t(p)] =
          r == root ? rowsOf(layer, 0, layer.height(), job.mode)
                    : receiveRows(t, r, kLayerTag, layer.width(), layer.height(), layer.format(), job.mode, job.sparse);
    }
    result.strip = mergeLayers(layers, job);
    return result;
  }
};

}  // namespace

std::unique_ptr<CompositingSchedule> makeSerialSchedule() { return std::make_unique<SerialSchedule>(); }

}  // namespace sb::detail
