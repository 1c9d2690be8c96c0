# libFuzzer targets (USVT_BUILD_FUZZERS=ON with clang)
