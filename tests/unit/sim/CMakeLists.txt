# unit tests: sim
