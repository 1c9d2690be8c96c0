# Unit tests for services/tools/record.
