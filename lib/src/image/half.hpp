#pragma once
// Half-float conversion shared by the image code (round to nearest even, via Imath).
#include <half.h>  // Imath, via pkg-config include path

#include <cstdint>

namespace sb::detail {

inline float halfToFloat(uint16_t bits) {
  Imath::half h;
  h.setBits(bits);
  return static_cast<float>(h);
}

inline uint16_t floatToHalf(float value) { return Imath::half(value).bits(); }

}  // namespace sb::detail
