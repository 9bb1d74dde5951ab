#pragma once
// Process-wide settings that large-frame work needs on glibc.

namespace sb {

/// Keeps freed heap memory mapped (glibc M_TRIM_THRESHOLD, M_MMAP_THRESHOLD, M_MMAP_MAX): frames,
/// layers and lavapipe's scene memory are tens of MiB, and by default every free hands
/// them back to the kernel and every new one faults them in again, which on lavapipe
/// costs most of a frame's time and of a composite's (docs/performance.md, "Renderer"). A
/// VulkanDevice on a CPU device calls this itself (VulkanDeviceOptions opts out).
void keepFreedMemoryMapped();

}  // namespace sb
