# Unit tests for services/tools/bus.
