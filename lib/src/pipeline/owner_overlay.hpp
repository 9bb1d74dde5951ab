#pragma once
// The overlay that shows who made each pixel: a node's layer footprint in its own colour
// (composited like the layers, so the front-most covering node wins), and on the display
// each tile's empty pixels in its cluster's dim colour with a white border.
#include <cstdint>

#include "sortboth/image.hpp"

namespace sb::detail {

/// The layer's footprint in node `node`'s colour (alpha 1 where the layer has coverage).
Image ownerLayer(const Image& layer, uint32_t node);
/// The composited owner tile of cluster `cluster` as the display shows it (in place).
void decorateOwnerTile(Image& owners, uint32_t cluster);

}  // namespace sb::detail
