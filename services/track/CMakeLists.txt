# services/track
