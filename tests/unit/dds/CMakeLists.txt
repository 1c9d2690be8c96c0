# unit tests: dds
