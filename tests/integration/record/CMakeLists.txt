# Integration tests for usvt-record.
