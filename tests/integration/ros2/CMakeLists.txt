# ROS 2 interop without ROS 2 (docs/ros2.md): usvt-ingest's ROS 2 sources and usvt-ros2-bridge against npm's
# @foxglove/rosmsg2-serialization (domain 47); skipped (77) without node/npm.
add_executable(usvt_test_ros2_peer ros2_peer.cpp)
target_link_libraries(usvt_test_ros2_peer PRIVATE usvt::ros2_dds usvt::record usvt::dds usvt::warnings)

add_test(NAME usvt_integration_ros2_interop
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/ros2_interop.sh" $<TARGET_FILE:usvt-ingest>
                 $<TARGET_FILE:usvt-ros2-bridge> $<TARGET_FILE:usvt_test_ros2_peer> "${CMAKE_CURRENT_SOURCE_DIR}"
                 "${CMAKE_CURRENT_BINARY_DIR}/interop" "${USVT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml" 47
                 "${USVT_SOURCE_DIR}/tests/fuzz/corpus/jpeg_header/tiny.jpg")
set_tests_properties(usvt_integration_ros2_interop PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
usvt_test_domains(usvt_integration_ros2_interop 47)

# The bridge's conversions without a bus.
usvt_add_test(usvt_ros2_convert_tests
  SOURCES ros2_convert_test.cpp
  LIBS usvt::ros2_convert
  LABELS unit)
