#include "sortboth/process_tuning.hpp"

#include <malloc.h>

namespace sb {

// glibc trims freed heap memory back to the kernel (madvise) as soon as the free top of
// an arena exceeds 128 KiB, and serves blocks above the mmap threshold with fresh mmaps.
// The threshold cannot be raised above 32 MiB, so a larger frame (over 2896x2896 RGBA8)
// would be a fresh mmap, page-faulted in, every frame: no mmaps at all keeps those blocks
// in the heap as well, where a freed frame is reused by the next. Trimming is off
// entirely (-1): any finite threshold hands a large enough frame back to the kernel after
// every frame, to be faulted in again.
void keepFreedMemoryMapped() {
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_MMAP_MAX, 0);
}

}  // namespace sb
