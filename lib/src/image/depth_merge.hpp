#pragma once
// The depth rule shared by the reference and the schedules: a pixel of `other` replaces
// the kept one when strictly nearer (ties keep the kept one, i.e. the lower layer).
#include <cstdint>
#include <cstring>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace sb::detail {

#if defined(__x86_64__)
// 8 RGBA8 pixels per step: one ordered less-than (false for NaN, like the scalar rule) and
// two blends. The scalar select below is not vectorised by the compiler at -O2.
__attribute__((target("avx2"))) inline uint64_t mergeNearerRgba8Avx2(uint8_t* colour, float* depth,
                                                                     const uint8_t* otherColour,
                                                                     const float* otherDepth, uint64_t pixels) {
  uint64_t i = 0;
  for (; i + 8 <= pixels; i += 8) {
    const __m256 mine = _mm256_loadu_ps(depth + i), theirs = _mm256_loadu_ps(otherDepth + i);
    const __m256 nearer = _mm256_cmp_ps(theirs, mine, _CMP_LT_OQ);
    _mm256_storeu_ps(depth + i, _mm256_blendv_ps(mine, theirs, nearer));
    auto* c = reinterpret_cast<__m256i*>(colour + 4 * i);
    const __m256i kept = _mm256_loadu_si256(c);
    const __m256i other = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(otherColour + 4 * i));
    _mm256_storeu_si256(c, _mm256_blendv_epi8(kept, other, _mm256_castps_si256(nearer)));
  }
  return i;
}
#endif

inline void mergeNearer(uint8_t* colour, float* depth, const uint8_t* otherColour, const float* otherDepth,
                        uint64_t pixels, uint32_t bytesPerPixel) {
  if (bytesPerPixel == 4) {  // RGBA8 as 32-bit words (memcpy: no aliasing), a branch-free select
    uint64_t start = 0;
#if defined(__x86_64__)
    if (__builtin_cpu_supports("avx2")) start = mergeNearerRgba8Avx2(colour, depth, otherColour, otherDepth, pixels);
#endif
    for (uint64_t i = start; i < pixels; ++i) {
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

#if defined(__x86_64__)
__attribute__((target("avx2"))) inline uint64_t nearerOrEmptyAvx2(const uint8_t* colour, const float* depth,
                                                                  uint64_t pixels, bool& all) {
  const __m256 far = _mm256_set1_ps(1.0f);
  __m256i ok = _mm256_set1_epi32(-1);
  uint64_t i = 0;
  for (; i + 8 <= pixels; i += 8) {
    const __m256 z = _mm256_loadu_ps(depth + i);
    const __m256i blank = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(colour + 4 * i)),
                                             _mm256_setzero_si256());
    const __m256 empty = _mm256_and_ps(_mm256_cmp_ps(z, far, _CMP_EQ_OQ), _mm256_castsi256_ps(blank));
    ok = _mm256_and_si256(ok, _mm256_castps_si256(_mm256_or_ps(_mm256_cmp_ps(z, far, _CMP_LT_OQ), empty)));
  }
  all = _mm256_movemask_ps(_mm256_castsi256_ps(ok)) == 0xff;
  return i;
}
#endif

/// True when every RGBA8 pixel is nearer than the far plane (depth 1.0) or empty (colour 0
/// at depth 1.0): then an empty layer in front of these pixels changes none of them.
inline bool nearerOrEmpty(const uint8_t* colour, const float* depth, uint64_t pixels) {
  bool all = true;
  uint64_t start = 0;
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) start = nearerOrEmptyAvx2(colour, depth, pixels, all);
#endif
  for (uint64_t i = start; i < pixels && all; ++i) {
    uint32_t word;
    std::memcpy(&word, colour + 4 * i, 4);
    all = depth[i] < 1.0f || (depth[i] == 1.0f && word == 0);
  }
  return all;
}

#if defined(__x86_64__)
__attribute__((target("avx2"))) inline uint64_t mergeInFrontRgba8Avx2(uint8_t* colour, float* depth,
                                                                      const uint8_t* frontColour,
                                                                      const uint8_t* frontDepth, uint64_t pixels) {
  uint64_t i = 0;
  for (; i + 8 <= pixels; i += 8) {
    const __m256 mine = _mm256_loadu_ps(depth + i);
    const __m256 front = _mm256_loadu_ps(reinterpret_cast<const float*>(frontDepth + 4 * i));
    const __m256 wins = _mm256_cmp_ps(mine, front, _CMP_NLT_UQ);  // !(mine < front): front wins ties and NaN
    _mm256_storeu_ps(depth + i, _mm256_blendv_ps(mine, front, wins));
    auto* c = reinterpret_cast<__m256i*>(colour + 4 * i);
    const __m256i other = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(frontColour + 4 * i));
    _mm256_storeu_si256(c, _mm256_blendv_epi8(_mm256_loadu_si256(c), other, _mm256_castps_si256(wins)));
  }
  return i;
}
#endif

/// The same rule with the pixels already in place behind: a `front` pixel (RGBA8, its
/// depth as unaligned bytes) replaces the kept one unless the kept one is strictly nearer,
/// exactly as mergeNearer(front, kept) would leave front.
inline void mergeInFrontRgba8(uint8_t* colour, float* depth, const uint8_t* frontColour, const uint8_t* frontDepth,
                              uint64_t pixels) {
  uint64_t start = 0;
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) start = mergeInFrontRgba8Avx2(colour, depth, frontColour, frontDepth, pixels);
#endif
  for (uint64_t i = start; i < pixels; ++i) {
    float front;
    std::memcpy(&front, frontDepth + 4 * i, 4);
    if (!(depth[i] < front)) {
      depth[i] = front;
      std::memcpy(colour + 4 * i, frontColour + 4 * i, 4);
    }
  }
}

}  // namespace sb::detail
