#pragma once
// The depth rule shared by the reference and the schedules: a pixel of `other` replaces
// the kept one when strictly nearer (ties keep the kept one, i.e. the lower layer).
#include <cstdint>
#include <cstring>

namespace sb::detail {

inline void mergeNearer(uint8_t* colour, float* depth, const uint8_t* otherColour, const float* otherDepth, uint64_t pixels,
                        uint32_t bytesPerPixel) {
  if (bytesPerPixel == 4) {  // RGBA8 as 32-bit words (memcpy: no aliasing): a branch-free select the compiler vectorises
    for (uint64_t i = 0; i < pixels; ++i) {
      const bool nearer = otherDepth[i] < depth[i];
      uint32_t mine, theirs;
      std::memcpy(&mine, colour + 4 * i, 4);
      std::memcpy(&theirs, otherColour + 4 * i, 4);
      mine = nearer ? theirs : mine;
      std::memcpy(colour + 4 * i, &mine, 4);
      depth[i] = nearer ? otherDepth[i] : depth[i];
    }
    return;
  }
  for (uint64_t i = 0; i < pixels; ++i) {
    if (otherDepth[i] < depth[i]) {
      depth[i] = otherDepth[i];
      std::memcpy(colour + i * bytesPerPixel, otherColour + i * bytesPerPixel, bytesPerPixel);
    }
  }
}

}  // namespace sb::detail
