# libFuzzer targets (USVT_BUILD_FUZZERS=ON with clang). Not run by ctest: see docs/dataset.md for the commands.
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DUSVT_BUILD_FUZZERS=ON -DUSVT_BUILD_TESTS=ON
#   cmake --build build-fuzz --target usvt_fuzzers
if(USVT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "USVT_BUILD_FUZZERS needs clang (libFuzzer); fuzz targets skipped with ${CMAKE_CXX_COMPILER_ID}")
  else()
    add_custom_target(usvt_fuzzers)
    # usvt_add_fuzzer(<name> <source> [extra libs...]): one libFuzzer executable linked with the instrumented
    # usvt::dataset and any extra libraries.
    function(usvt_add_fuzzer name source)
      add_executable(${name} ${source})
      target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
                             -fno-sanitize-recover=undefined)
      target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
      target_link_libraries(${name} PRIVATE usvt::dataset usvt::warnings ${ARGN})
      add_dependencies(usvt_fuzzers ${name})
    endfunction()
    usvt_add_fuzzer(usvt_fuzz_radar_csv radar_csv_fuzz.cpp)
    usvt_add_fuzzer(usvt_fuzz_mot mot_fuzz.cpp)
    usvt_add_fuzzer(usvt_fuzz_eval_mot eval_mot_fuzz.cpp usvt::eval)
    usvt_add_fuzzer(usvt_fuzz_track_det track_det_fuzz.cpp usvt::track_process)
    usvt_add_fuzzer(usvt_fuzz_seqinfo seqinfo_fuzz.cpp)
    usvt_add_fuzzer(usvt_fuzz_calibration calibration_fuzz.cpp)
    usvt_add_fuzzer(usvt_fuzz_nav_csv nav_csv_fuzz.cpp)
    usvt_add_fuzzer(usvt_fuzz_track_radar_csv track_radar_csv_fuzz.cpp)
    usvt_add_fuzzer(usvt_fuzz_mcap_reader mcap_reader_fuzz.cpp usvt::mcap)
    usvt_add_fuzzer(usvt_fuzz_nmea nmea_fuzz.cpp usvt::ingest)
    usvt_add_fuzzer(usvt_fuzz_datagram datagram_fuzz.cpp usvt::ingest)
    usvt_add_fuzzer(usvt_fuzz_jpeg_header jpeg_header_fuzz.cpp usvt::common)
    usvt_add_fuzzer(usvt_fuzz_detect_frame detect_frame_fuzz.cpp usvt::detect)
    usvt_add_fuzzer(usvt_fuzz_yolo_decode yolo_decode_fuzz.cpp usvt::detect)
  endif()
endif()
