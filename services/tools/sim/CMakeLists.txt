# services/tools/sim
