# usvt::runtime: signals, the allocator set-up, systemd notify protocol and watchdog, stage health. No DDS.
add_library(usvt_runtime STATIC
  src/allocator.cpp
  src/crash_report.cpp
  src/notify.cpp
  src/health.cpp
  src/service.cpp
)
add_library(usvt::runtime ALIAS usvt_runtime)
target_include_directories(usvt_runtime PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_runtime PUBLIC usvt::common Threads::Threads PRIVATE usvt::warnings)
