usvt_add_test(usvt_dds_tests
  SOURCES qos_test.cpp socket_buffers_test.cpp
  LIBS usvt::dds usvt_test_support
  LABELS unit dds
  DOMAINS 1 2 3)
