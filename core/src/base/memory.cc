#include "otsv/base/memory.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace otsv {

bool RetainFreedMemory() {
#if defined(__GLIBC__)
  // Setting either turns off glibc's dynamic mmap threshold, which would otherwise start at
  // 128 KiB and let every image-sized buffer be mapped and unmapped.
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024) == 1;
  return mmap_ok && trim_ok;
#else
  return true;
#endif
}

}  // namespace otsv
