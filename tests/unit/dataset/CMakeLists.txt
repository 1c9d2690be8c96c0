# unit tests: dataset I/O and the camera model
usvt_add_test(usvt_dataset_tests
  SOURCES
    seqinfo_mot_test.cpp
    mot_fields_test.cpp
    mot_rows_test.cpp
    radar_csv_test.cpp
    track_radar_csv_test.cpp
    nav_calib_test.cpp
    layout_test.cpp
    camera_model_test.cpp
    text_util_test.cpp
  LIBS usvt::dataset usvt::geometry opencv_core opencv_calib3d
  LABELS unit)
# text_util_test exercises the library's internal number parsing directly.
target_include_directories(usvt_dataset_tests PRIVATE "${USVT_SOURCE_DIR}/common/dataset/src")
