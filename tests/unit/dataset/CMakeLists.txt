# unit tests: dataset
