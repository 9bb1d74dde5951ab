#pragma once
// What this process may still allocate, and whether a frame of a given size fits in it:
// asked before work starts, so a size that cannot fit is refused by name instead of
// ending in a bare std::bad_alloc, a Vulkan out-of-memory or swapping, frames later.
#include <cstdint>

namespace sb {

/// Bytes this process can still allocate: the least of the machine's MemAvailable, the
/// headroom under its cgroup's memory.max and under its address-space limit (ulimit -v).
/// 0 when none of them is known.
uint64_t availableMemoryBytes();

/// The most this process has been resident in memory so far (VmHWM), 0 when unknown.
uint64_t peakResidentBytes();

/// Bytes a frame of width x height costs on the rank that holds all of it: colour and
/// depth targets at the widest format, their readback copies, the host image and the
/// EXR writer's float copy (an upper estimate; docs/architecture.md).
uint64_t frameMemoryBytes(uint32_t width, uint32_t height);

/// Throws sb::Error(InvalidArgument), naming the size, the bytes and the limit, when
/// frameMemoryBytes(width, height) exceeds availableMemoryBytes().
void checkFrameFits(uint32_t width, uint32_t height);

}  // namespace sb
