# services/sync
