# unit tests: ingest
