# unit tests: detect
