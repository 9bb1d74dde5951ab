#pragma once
// The base of the partitioners that split the screen into regions: it checks the request,
// projects the units, lets the algorithm place one set of rectangles per node, then lists
// each node's groups and measures the result the same way for every algorithm.
#include <vector>

#include "partition/screen_projection.hpp"
#include "sortboth/partition.hpp"

namespace sb::detail {

/// Which units each node got, as an algorithm that tracked them while cutting knows.
struct UnitListing {
  const std::vector<std::vector<uint32_t>>* nodeItems;  ///< per node: indices into intervals
  const std::vector<ScreenInterval>* intervals;         ///< the frame's intervals plus any refined ones
};

class RegionPartitioner : public Partitioner {
 public:
  Partition partition(const PartitionRequest& request) override;

 protected:
  /// The algorithm: rectangles per node (groups are assigned afterwards, the same way for all).
  virtual std::vector<std::vector<Rect>> regions(const PartitionRequest& request,
                                                 const std::vector<ScreenInterval>& intervals) = 0;
  /// The units per node from the last regions() call, when the algorithm tracked them;
  /// empty: every unit touching a node's rectangles is listed for it.
  virtual std::optional<UnitListing> unitListing() const { return std::nullopt; }
};

}  // namespace sb::detail
