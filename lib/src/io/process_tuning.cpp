#include "sortboth/process_tuning.hpp"

#include <malloc.h>

namespace sb {

// glibc trims freed heap memory back to the kernel (madvise) as soon as the free top of
// an arena exceeds 128 KiB, and serves blocks above the mmap threshold with fresh mmaps.
void keepFreedMemoryMapped() {
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum; keeps big blocks in the heap too
}

}  // namespace sb
