#pragma once
// sb::ResponseShares: how much of the frame each cluster should get so that its tile
// reaches rank 0 when the others' do. Render feedback balances render times, but a
// cluster behind a slow or late link answers later whatever it draws; its response time
// (assignment sent to tile received, at rank 0) minus its render time is what its link
// and compositing add. Shares that even out overhead plus render time move work away
// from it (docs/partitioning.md, "Response feedback").
#include <vector>

namespace sb {

/// The clusters' shares of the frame, in proportion to their capabilities at first.
class ResponseShares {
 public:
  /// Per cluster (> 0 and finite). Throws sb::Error(InvalidArgument) otherwise.
  explicit ResponseShares(std::vector<float> capability);

  /// The weights to partition the next frame by (DPBP's cluster capabilities): each
  /// cluster's share of the frame times the sum of the capabilities.
  const std::vector<float>& weights() const { return weights_; }

  /// Learns from one frame, per cluster: its response time and its slowest node's render
  /// time, in ms. Overheads (response minus render) are smoothed over frames; the next
  /// shares make overhead plus render time equal wherever that leaves a cluster more than
  /// kLeastShare of its capability's share, and give the others that least share. A frame
  /// that drew nothing teaches nothing. Throws sb::Error(InvalidArgument) for a wrong size
  /// or a negative or non-finite time.
  void learn(const std::vector<double>& responseMs, const std::vector<double>& renderMs);

  /// The smoothed overhead of each cluster (ms; 0 before the first frame).
  const std::vector<double>& overheadMs() const { return overheadMs_; }

  /// The least share a cluster keeps, as a fraction of its capability's share: it goes on
  /// drawing, so its times keep saying when its link is well again.
  static constexpr double kLeastShare = 0.05;

 private:
  std::vector<float> capability_, weights_;
  std::vector<double> overheadMs_;
  bool learnt_ = false;
};

}  // namespace sb
