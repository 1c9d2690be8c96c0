# unit tests: track
