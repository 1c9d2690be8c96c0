# services/tools/spy
# usvt-spy: topics, processes, samples of any type as JSON, rates, bandwidth, delays, IDL, stage health.
# Everything goes through usvt::bus; no message type is compiled in.
add_executable(usvt-spy src/main.cpp)
target_link_libraries(usvt-spy PRIVATE usvt::bus usvt::dds usvt::common CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-spy RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
