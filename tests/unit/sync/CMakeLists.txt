# unit tests: sync
