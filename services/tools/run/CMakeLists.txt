# services/tools/run
