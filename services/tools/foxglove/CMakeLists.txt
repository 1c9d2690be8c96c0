# services/tools/foxglove: usvt::foxglove (usvt samples as Foxglove well-known JSON messages; used by
# usvt-record --foxglove) and usvt-foxglove, a Foxglove WebSocket server (foxglove.websocket.v1) on the bus.
add_library(usvt_foxglove STATIC
  lib/src/json.cpp
  lib/src/schemas.cpp
  lib/src/convert.cpp
)
add_library(usvt::foxglove ALIAS usvt_foxglove)
target_include_directories(usvt_foxglove PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_foxglove PUBLIC usvt::common usvt::bus PRIVATE usvt::warnings)
