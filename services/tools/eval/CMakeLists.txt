# services/tools/eval
