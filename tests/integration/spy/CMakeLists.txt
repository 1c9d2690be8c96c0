# Integration tests for usvt-spy.
