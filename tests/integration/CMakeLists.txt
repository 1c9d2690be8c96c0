# Integration tests: real processes over real Cyclone DDS (loopback config, one domain id per test).
add_executable(usvt_test_radar_publisher programs/radar_publisher.cpp)
target_link_libraries(usvt_test_radar_publisher PRIVATE usvt::dds usvt_test_support usvt::warnings)
add_executable(usvt_test_service_peer programs/service_peer.cpp)
target_link_libraries(usvt_test_service_peer PRIVATE usvt::runtime usvt::warnings)

usvt_add_test(usvt_integration_dds_tests
  SOURCES dds_process_test.cpp
  LIBS usvt::dds usvt_test_support
  LABELS integration)
add_dependencies(usvt_integration_dds_tests usvt_test_radar_publisher usvt_test_service_peer)

add_subdirectory(spy)
add_subdirectory(record)
add_subdirectory(launch)
