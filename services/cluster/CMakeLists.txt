# services/cluster
