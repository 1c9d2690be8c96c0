# services/tools/record: usvt::mcap (the MCAP format, no DDS), usvt::record (DDS raw-CDR recording and replay)
# and the usvt-record / usvt-play tools.

# zstd and lz4 chunk compression when their development packages are installed; "none" always works.
find_package(PkgConfig QUIET)
pkg_check_modules(USVT_ZSTD QUIET IMPORTED_TARGET libzstd)
pkg_check_modules(USVT_LZ4 QUIET IMPORTED_TARGET liblz4)

add_library(usvt_mcap STATIC
  src/format.cpp
  src/writer.cpp
  src/reader.cpp
)
add_library(usvt::mcap ALIAS usvt_mcap)
target_include_directories(usvt_mcap PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_mcap PUBLIC usvt::common PRIVATE usvt::warnings)
set_target_properties(usvt_mcap PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(USVT_ZSTD_FOUND)
  target_compile_definitions(usvt_mcap PRIVATE USVT_MCAP_HAVE_ZSTD)
  target_link_libraries(usvt_mcap PRIVATE PkgConfig::USVT_ZSTD)
endif()
if(USVT_LZ4_FOUND)
  target_compile_definitions(usvt_mcap PRIVATE USVT_MCAP_HAVE_LZ4)
  target_link_libraries(usvt_mcap PRIVATE PkgConfig::USVT_LZ4)
endif()
