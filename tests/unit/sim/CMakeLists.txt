# unit tests: sim
usvt_add_test(usvt_sim_tests
  SOURCES sim_test.cpp
  LIBS usvt::sim usvt::dataset usvt::geometry
  LABELS unit)
