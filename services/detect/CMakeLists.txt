# services/detect
