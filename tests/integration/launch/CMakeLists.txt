# Integration tests for usvt-launch.
