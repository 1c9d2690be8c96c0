usvt_add_test(test_cluster_dbscan SOURCES test_dbscan.cpp LIBS usvt::cluster LABELS unit)
usvt_add_test(test_cluster_dbscan_parity SOURCES test_dbscan_sklearn_parity.cpp LIBS usvt::cluster LABELS unit)
