# unit tests: eval
