# usvt::launch: pipeline files and the process supervisor (no DDS); usvt-launch: the launcher with a health view.
add_library(usvt_launch STATIC lib/src/pipeline_file.cpp lib/src/supervisor.cpp)
add_library(usvt::launch ALIAS usvt_launch)
target_include_directories(usvt_launch PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_launch PUBLIC usvt::common PRIVATE usvt::warnings)

add_executable(usvt-launch src/main.cpp)
target_link_libraries(usvt-launch PRIVATE usvt::launch usvt::dds CLI11::CLI11 usvt::warnings)
