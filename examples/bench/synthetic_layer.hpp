#pragma once
// Synthetic compositing layers for the composite benchmarks (in-process and MPI).
#include <cstdint>

#include "sortboth/image.hpp"

namespace sb::bench {

/// An RGBA8 layer with depth: a centred band of `coverage` of the rows holds pixels of
/// pseudo-random colour and depth (seeded by index) at `alpha`, colour premultiplied
/// (255: opaque); the rest is empty.
Image syntheticLayer(uint32_t width, uint32_t height, uint32_t index, double coverage, uint8_t alpha = 255);

}  // namespace sb::bench
