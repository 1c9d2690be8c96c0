# unit tests: geometry
