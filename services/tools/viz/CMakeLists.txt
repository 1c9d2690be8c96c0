# services/tools/viz
