#pragma once
// Shared by the libFuzzer targets: a check that aborts (so libFuzzer records the input) when a property
// fails.

#include <cstdio>
#include <cstdlib>

#define USVT_FUZZ_CHECK(condition)                                                          \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      std::fprintf(stderr, "%s:%d: property failed: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)
