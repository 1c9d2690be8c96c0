add_executable(usvt-bench-dds-hop dds_hop.cpp)
target_link_libraries(usvt-bench-dds-hop PRIVATE usvt::dds usvt::warnings)
