# services/tools/bus: generic DDS bus access (discovery, type objects, raw CDR) shared by spy and record.
