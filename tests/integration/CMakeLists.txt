# Integration tests: real processes over real Cyclone DDS (loopback config, one domain id per test).
add_executable(usvt_test_radar_publisher programs/radar_publisher.cpp)
target_link_libraries(usvt_test_radar_publisher PRIVATE usvt::dds usvt_test_support usvt::warnings)
add_executable(usvt_test_service_peer programs/service_peer.cpp)
target_link_libraries(usvt_test_service_peer PRIVATE usvt::runtime usvt::warnings)

usvt_add_test(usvt_integration_dds_tests
  SOURCES dds_process_test.cpp
  LIBS usvt::dds usvt_test_support
  LABELS integration
  DOMAINS 11)
add_dependencies(usvt_integration_dds_tests usvt_test_radar_publisher usvt_test_service_peer)

add_subdirectory(spy)
add_subdirectory(record)
add_subdirectory(foxglove)
add_subdirectory(launch)
add_subdirectory(flow)
add_subdirectory(sync)
add_subdirectory(ros2)

# Five stage processes in lockstep over DDS give tracks byte-identical to the in-process runner.
foreach(case IN ITEMS "25;bytetrack;on" "26;ocsort;off" "27;hybridsort;on" "93;bytetrack;fusion" "94;ocsort;fusion")
  list(GET case 0 domain)
  list(GET case 1 tracker)
  list(GET case 2 rcm)
  add_test(NAME pipeline_replay_identical_${tracker}_rcm_${rcm}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_replay.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${tracker} ${rcm})
  set_tests_properties(pipeline_replay_identical_${tracker}_rcm_${rcm} PROPERTIES LABELS integration TIMEOUT 120)
  usvt_test_domains(pipeline_replay_identical_${tracker}_rcm_${rcm} ${domain})
endforeach()
# BoT-SORT compensating the camera motion from the IMU body rates: the tracker process also reads the synced
# frames' ego pose and the calibration.
add_test(NAME pipeline_replay_identical_botsort_cmc_imu
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_replay.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR} 28
                 botsort on imu)
set_tests_properties(pipeline_replay_identical_botsort_cmc_imu PROPERTIES LABELS integration TIMEOUT 120)
usvt_test_domains(pipeline_replay_identical_botsort_cmc_imu 28)
add_subdirectory(security)

# usvt-ingest live: sensor sender + a video file -> usvt-ingest (live) -> a subscriber process (domain 45).
add_executable(usvt_test_ingest_live_subscriber ingest/live_subscriber.cpp)
target_link_libraries(usvt_test_ingest_live_subscriber PRIVATE usvt::dds usvt::warnings)
usvt_add_test(usvt_integration_ingest_live_tests
  SOURCES ingest/live_ingest_test.cpp
  LIBS usvt::ingest usvt::dataset usvt_test_support opencv_core opencv_imgcodecs opencv_videoio
  LABELS integration
  DOMAINS 45)
add_dependencies(usvt_integration_ingest_live_tests usvt_test_ingest_live_subscriber usvt-ingest usvt-sensor-send)
# Boat and shore in two network namespaces over a link with Cyclone-injected loss (issue #12): 0 and 50 per mille.
# Needs root or CAP_NET_ADMIN for `ip netns`, and / a mount point for `ip netns exec`; skipped (exit 77) otherwise.
foreach(case IN ITEMS "50;0" "51;50")
  list(GET case 0 domain)
  list(GET case 1 loss)
  add_test(NAME two_host_lossy_link_${loss}_permille
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns/two_host.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${loss})
  # Serial: the lossy case checks that every reliable sample arrives, which needs repairs to keep up.
  set_tests_properties(two_host_lossy_link_${loss}_permille PROPERTIES LABELS integration TIMEOUT 240
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  usvt_test_domains(two_host_lossy_link_${loss}_permille ${domain})
endforeach()

