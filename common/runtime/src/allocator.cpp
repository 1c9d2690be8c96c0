#include "usvt/runtime/allocator.hpp"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace usvt::runtime {

namespace {

bool user_tuned_malloc() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return std::getenv("MALLOC_MMAP_THRESHOLD_") != nullptr ||
         std::getenv("MALLOC_TRIM_THRESHOLD_") != nullptr ||
         (tunables != nullptr && std::strstr(tunables, "glibc.malloc.") != nullptr);
}

}  // namespace

bool keep_large_allocations_in_heap() {
#if defined(__GLIBC__)
  if (user_tuned_malloc()) return false;
  constexpr int kMmapThreshold = 32 * 1024 * 1024;  // DEFAULT_MMAP_THRESHOLD_MAX for 64-bit glibc
  constexpr int kTrimThreshold = 64 * 1024 * 1024;
  const int mmap_threshold = sizeof(long) >= 8 ? kMmapThreshold : 512 * 1024;  // 32-bit maximum: 512 KiB
  return mallopt(M_MMAP_THRESHOLD, mmap_threshold) == 1 && mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
#else
  return false;
#endif
}

}  // namespace usvt::runtime
