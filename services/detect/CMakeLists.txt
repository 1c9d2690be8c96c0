# services/detect: usvt::detect (the detector library: classic, onnx and file backends, camera motion; no DDS)
# and usvt-detect (offline: a directory of images in, MOT det rows out).
add_library(usvt_detect STATIC
  lib/src/config.cpp
  lib/src/yolo_decode.cpp
  lib/src/nanodet_decode.cpp
  lib/src/image.cpp
  lib/src/onnx_backend.cpp
  lib/src/classic_backend.cpp
  lib/src/motion.cpp
  lib/src/detector.cpp
)
add_library(usvt::detect ALIAS usvt_detect)
target_include_directories(usvt_detect PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include"
                           PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/lib/src")
target_link_libraries(usvt_detect
  PUBLIC usvt::common
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn opencv_video opencv_calib3d usvt::warnings)
set_target_properties(usvt_detect PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The file backend reads det.txt through usvt::dataset's MOT reader; without it the backend reports itself
# unavailable at start-up.
set(usvt_detect_dataset_sources "")
if(TARGET usvt_dataset)
  get_target_property(usvt_detect_dataset_sources usvt_dataset SOURCES)
endif()
if("src/mot.cpp" IN_LIST usvt_detect_dataset_sources)
  target_sources(usvt_detect PRIVATE lib/src/file_backend.cpp)
  target_link_libraries(usvt_detect PRIVATE usvt::dataset)
  target_compile_definitions(usvt_detect PRIVATE USVT_DETECT_HAVE_DATASET=1)
endif()

add_executable(usvt-detect src/main.cpp src/dds_node.cpp)
target_link_libraries(usvt-detect PRIVATE usvt::dds usvt::detect usvt::dataset CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-detect RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
