# integration tests (multi-process over DDS)
