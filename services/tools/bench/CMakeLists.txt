# services/tools/bench
