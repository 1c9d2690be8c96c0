# unit tests: runtime
