# services/tools/calib
