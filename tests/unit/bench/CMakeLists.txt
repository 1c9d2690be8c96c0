# Unit tests for services/tools/bench.
