#pragma once
// sb::ScreenCostMap: measured render time per unit of estimated cost, over the screen,
// learned from earlier frames. DPBP's estimate (triangles + k * pixels) cannot see what
// makes one part of the screen slower per triangle than another (how many fragments a
// triangle covers, how many fail the depth test early); coherent frames repeat it, so the
// time each tile really took corrects the next frame's unit weights where it lay.
#include <cstdint>
#include <vector>

#include "sortboth/geometry.hpp"
#include "sortboth/partition.hpp"

namespace sb {

/// A grid of factors over a frame (cells of cellPixels x cellPixels), all 1 at first.
class ScreenCostMap {
 public:
  /// Throws sb::Error(InvalidArgument) for an empty frame or cellPixels == 0.
  ScreenCostMap(uint32_t frameWidth, uint32_t frameHeight, uint32_t cellPixels = 16);

  uint32_t frameWidth() const { return width_; }
  uint32_t frameHeight() const { return height_; }

  /// The factor of the cell holding pixel (x, y) (clamped to the frame).
  float factorAt(uint32_t x, uint32_t y) const;

  /// Learns from one frame. Region j (its rects) was estimated at estimated[j] cost units
  /// (with this map's factors already applied) and took measured[j] ms of render work on
  /// reference-speed nodes (the sum over a cluster's nodes; capability taken out). Each
  /// region's cells move by (its ms per cost unit / the frame's)^gain, so a region that was
  /// slower than its estimate weighs more next frame (the cells whose centre it holds, or,
  /// for a region smaller than a cell, the cell under its centre). Regions with no estimate or no time
  /// teach nothing. Factors stay in [1/16, 16]. Throws sb::Error(InvalidArgument) when the
  /// three lists differ in length or a value is negative or not finite.
  void learn(const std::vector<std::vector<Rect>>& regions, const std::vector<double>& estimated,
             const std::vector<double>& measured, double gain = 0.75);
  /// The same for the regions of a partition and their NodeWork::cost, with measured[j]
  /// the render work of region j (its cluster's nodes' ms times their capabilities).
  void learn(const Partition& partition, const std::vector<double>& measured, double gain = 0.75);

  /// Back to all 1.
  void reset();

 private:
  uint32_t width_, height_, cell_, columns_, rows_;
  std::vector<float> factors_;  // row-major, columns_ x rows_
};

}  // namespace sb
