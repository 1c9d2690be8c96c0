# Project-wide warning and sanitizer settings, applied through the usvt_warnings interface target.
option(USVT_WERROR "Treat compiler warnings as errors" OFF)
option(USVT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(USVT_BUILD_TESTS "Build the unit and integration tests" ON)
option(USVT_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" ON)
option(USVT_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

add_library(usvt_warnings INTERFACE)
add_library(usvt::warnings ALIAS usvt_warnings)
target_compile_options(usvt_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic>
  $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-Wall>)
# The same floating point on every target: GCC and Clang contract a * b + c into one fused multiply-add where
# the instruction set has it (always on aarch64, on x86-64 only with -march=haswell or later). Its other
# rounding made results differ between the desk and the boat (found by the aarch64 unit tests), and tracks,
# TrackEval parity and lockstep byte-identity must not depend on the machine.
add_compile_options($<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>
                    $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-ffp-contract=off>)
if(USVT_WERROR)
  target_compile_options(usvt_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()

# Fuzz builds instrument every library for coverage (the fuzzer targets add -fsanitize=fuzzer at link), so
# libFuzzer is guided through the parsers, not only through the harnesses.
if(USVT_BUILD_FUZZERS AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(USVT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
