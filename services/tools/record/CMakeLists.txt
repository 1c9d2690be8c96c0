# services/tools/record
