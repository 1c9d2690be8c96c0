#pragma once
// Large buffers stay in the heap. glibc's malloc serves every request above its mmap threshold (128 KiB at
// start, raised only by what was freed before) with a fresh mapping and unmaps it on free, so a stage that
// allocates image-sized scratch every frame (a decoded JPEG, OpenCV's corner and pyramid buffers) takes one
// page fault per 4 KiB of it, every frame. Under a hypervisor a fault costs microseconds: on the 2-core
// development machine this was two thirds of the camera-motion estimate (docs/performance.md).

namespace usvt::runtime {

// Fixes the mmap threshold at 32 MiB (glibc's maximum on 64-bit) and keeps up to 64 MiB of freed memory at
// the heap's top, so a steady per-frame allocation pattern reuses the same pages. Leaves the allocator as it
// is, and returns false, where the C library is not glibc or where the user set malloc's own environment
// (MALLOC_MMAP_THRESHOLD_, MALLOC_TRIM_THRESHOLD_ or a glibc.malloc tunable in GLIBC_TUNABLES). Call it once,
// early in main; usvt::runtime::Service does it for every stage process.
bool keep_large_allocations_in_heap();

}  // namespace usvt::runtime
