# services/ingest
