# Tracker time per frame: 10 / 20 / 100 / 1000 objects, every tracker, with and without RCM.
usvt_add_benchmark(usvt_track_bench SOURCES bench_trackers.cpp LIBS usvt::track)
# Field robustness: frame drops / 10 Hz replay of a det.txt, and the 1,000,000-frame soak.
add_executable(usvt_track_field track_field.cpp)
target_link_libraries(usvt_track_field PRIVATE usvt::track usvt::warnings)
