# services/tools/spy
