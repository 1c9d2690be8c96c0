# services/tools/launch
