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

# The usvt IDL text, embedded for the MCAP "omgidl" schemas (dependencies first).
set(usvt_record_idl_text "")
foreach(idl IN ITEMS common camera radar navigation calibration sync detection cluster track health control)
  file(READ "${USVT_SOURCE_DIR}/idl/${idl}.idl" idl_content)
  string(APPEND usvt_record_idl_text "${idl_content}\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${USVT_SOURCE_DIR}/idl/${idl}.idl")
endforeach()
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/usvt_idl_text.cpp.tmp"
     "namespace usvt::record {\nextern const char* const kUsvtIdlText;\nconst char* const kUsvtIdlText = R\"usvtidl(${usvt_record_idl_text})usvtidl\";\n}\n")
configure_file("${CMAKE_CURRENT_BINARY_DIR}/usvt_idl_text.cpp.tmp" "${CMAKE_CURRENT_BINARY_DIR}/usvt_idl_text.cpp"
               COPYONLY)

# usvt::record: DDS recording and replay of raw CDR for any type.
add_library(usvt_record STATIC
  src/schemas.cpp
  src/raw_cdr.cpp
  src/compiled_types.cpp
  src/recorder.cpp
  src/player.cpp
  src/xcdr.cpp
  src/foxglove_channels.cpp
  src/foxglove_convert.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/usvt_idl_text.cpp"
)
add_library(usvt::record ALIAS usvt_record)
target_include_directories(usvt_record PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_record PUBLIC usvt::mcap usvt::dds usvt::bus CycloneDDS::ddsc
                                   PRIVATE usvt::foxglove usvt::warnings)
target_compile_definitions(usvt_record PRIVATE USVT_RECORD_VERSION="${PROJECT_VERSION}")

add_executable(usvt-record src/record_main.cpp)
target_link_libraries(usvt-record PRIVATE usvt::record usvt::runtime CLI11::CLI11 usvt::warnings)
target_compile_definitions(usvt-record PRIVATE USVT_RECORD_VERSION="${PROJECT_VERSION}")
add_executable(usvt-play src/play_main.cpp)
target_link_libraries(usvt-play PRIVATE usvt::record usvt::runtime CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-record usvt-play RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
