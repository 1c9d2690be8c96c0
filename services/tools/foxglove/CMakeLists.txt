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

# usvt-foxglove: Boost.Beast (header-only, Debian libboost-dev) for the WebSocket server.
find_package(Boost 1.70 QUIET)
if(Boost_FOUND)
  find_package(Threads REQUIRED)
  add_executable(usvt-foxglove src/main.cpp src/ws_server.cpp)
  target_link_libraries(usvt-foxglove PRIVATE usvt::foxglove usvt::record usvt::bus usvt::dds usvt::runtime Boost::boost
                                              Threads::Threads CLI11::CLI11 usvt::warnings)
  install(TARGETS usvt-foxglove RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "usvt-foxglove not built: Boost (libboost-dev, for Boost.Beast) not found")
endif()
