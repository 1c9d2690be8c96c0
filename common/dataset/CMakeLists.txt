# usvt::dataset: reads and writes the USVTrack layout (MOT-challenge images, per-frame radar CSVs, GPS/IMU CSVs,
# calibration). No DDS, no OpenCV. Format reference: docs/dataset.md.
add_library(usvt_dataset STATIC
  src/text_util.cpp
  src/fields.cpp
  src/parse_report.cpp
  src/classes.cpp
  src/seqinfo.cpp
  src/mot_rows.cpp
  src/mot.cpp
  src/radar_csv.cpp
  src/nav_csv.cpp
  src/track_radar_csv.cpp
  src/calibration_io.cpp
  src/layout.cpp
)
add_library(usvt::dataset ALIAS usvt_dataset)
target_include_directories(usvt_dataset PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_dataset PUBLIC usvt::common PRIVATE yaml-cpp usvt::warnings)
set_target_properties(usvt_dataset PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Fuzz builds: instrument the parsers for coverage and sanitizers (tests/fuzz links them into libFuzzer targets).
if(USVT_BUILD_FUZZERS AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(usvt_dataset PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(usvt_dataset INTERFACE -fsanitize=address,undefined)
endif()
