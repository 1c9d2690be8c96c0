# The tracker process's own pieces (services/track/src), without DDS: the offline det.txt reader, the tracks and
# state files and their persistence, the frame order guard.
usvt_add_test(usvt_unit_track_process_tests
  SOURCES det_file_test.cpp tracker_files_test.cpp persistence_test.cpp frame_order_test.cpp
  LIBS usvt::track_process
  LABELS unit)
add_dependencies(usvt_unit_track_process_tests usvt-track)
