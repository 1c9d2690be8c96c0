usvt_add_test(usvt_dds_tests
  SOURCES qos_test.cpp socket_buffers_test.cpp
  LIBS usvt::dds usvt_test_support
  LABELS unit dds
  DOMAINS 1 2 3)

# The stage processes' shared main loop (usvt/dds/stage_loop.hpp): own executable, since its cases send the
# process SIGHUP and so every thread must block it (a Node built first in each case).
usvt_add_test(usvt_dds_stage_loop_tests
  SOURCES stage_loop_test.cpp
  LIBS usvt::dds usvt_test_support
  LABELS unit dds
  DOMAINS 83 84)
