# services/tools
