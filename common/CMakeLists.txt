# usvt::common: status/expected, typed YAML configuration, logging, and the plain value types every stage library
# uses. No DDS in here: stage libraries link only this.
add_library(usvt_common STATIC
  src/status.cpp
  src/log.cpp
  src/config.cpp
  src/geometry_names.cpp
  src/jpeg_header.cpp
  src/version.cpp
)
add_library(usvt::common ALIAS usvt_common)
target_include_directories(usvt_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_common PUBLIC spdlog::spdlog PRIVATE yaml-cpp usvt::warnings)
set_source_files_properties(src/version.cpp PROPERTIES COMPILE_DEFINITIONS "USVT_VERSION=\"${PROJECT_VERSION}\"")
set_target_properties(usvt_common PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(runtime)
add_subdirectory(dds)
add_subdirectory(geometry)
add_subdirectory(dataset)
