# usvt::dds: RAII wrappers over the Cyclone DDS C API, QoS profiles, typed endpoints for the usvt messages,
# the health publisher. Stage libraries never link this; only the thin processes and tools do.
add_library(usvt_dds STATIC
  src/entity.cpp
  src/participant.cpp
  src/endpoint.cpp
  src/health_publisher.cpp
  src/convert.cpp
  src/node.cpp
  src/socket_buffers.cpp
  src/entry_time.cpp
  src/stage_loop.cpp
  src/user_data.cpp
)
add_library(usvt::dds ALIAS usvt_dds)
target_include_directories(usvt_dds PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_dds PUBLIC usvt::common usvt::runtime usvt::idl CycloneDDS::ddsc PRIVATE CLI11::CLI11 usvt::warnings)
