#pragma once
// The RGBA8 over kernel of the reference (AVX2 when the CPU has it), for code that
// composites runs of pixels in place.
#include <cstddef>
#include <cstdint>

namespace sb::detail {

/// acc = front over acc for `bytes` bytes of premultiplied RGBA8 (exact, as compositeOver).
void overRgba8Into(const uint8_t* front, uint8_t* acc, size_t bytes);
/// front = front over back, in place in the front run (exact, as compositeOver).
void overRgba8Under(uint8_t* front, const uint8_t* back, size_t bytes);

}  // namespace sb::detail
