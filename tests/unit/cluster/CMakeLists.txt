# unit tests: cluster
