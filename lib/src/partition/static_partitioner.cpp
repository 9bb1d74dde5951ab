// static: the frame cut by area alone (capability-weighted), ignoring the scene. With
// equal weights these are n equal tiles.
#include "partition/bisection.hpp"

namespace sb::detail {
namespace {

class StaticPartitioner final : public BisectionPartitioner {
 public:
  const char* name() const override { return "static"; }

 protected:
  uint32_t chooseCut(const CutProblem& p, const std::vector<ScreenInterval>&) override { return proportionalCut(p); }
};

}  // namespace

std::unique_ptr<Partitioner> makeStaticPartitioner() { return std::make_unique<StaticPartitioner>(); }

}  // namespace sb::detail
