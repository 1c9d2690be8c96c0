# Integration tests for usvt-record / usvt-play (domains 34-36).
add_executable(usvt_test_record_publisher record_publisher.cpp)
target_link_libraries(usvt_test_record_publisher PRIVATE usvt::dds usvt_test_support usvt::warnings)
