#!/usr/bin/env python3
"""Reference labels from scikit-learn for the DBSCAN parity test.

Usage: sklearn_dbscan.py CASE_DIR
Each CASE_DIR/case_*.txt holds a header line "eps min_samples dims w1 .. wdims" and then one row of raw
features per line. The features are weighted here (X = raw * w, float64) and clustered with
sklearn.cluster.DBSCAN(eps=eps, min_samples=min_samples) with every other argument left at its default.
Labels go to case_*.labels, one per line. Exit code 3: scikit-learn is not importable.
"""
import glob
import os
import sys

try:
    import numpy as np
    from sklearn.cluster import DBSCAN
except ImportError as exc:  # the C++ test reports this as a skip
    print(f"scikit-learn not available: {exc}", file=sys.stderr)
    sys.exit(3)


def main() -> int:
    case_dir = sys.argv[1]
    for path in sorted(glob.glob(os.path.join(case_dir, "case_*.txt"))):
        with open(path, encoding="ascii") as handle:
            header = handle.readline().split()
            eps = float(header[0])
            min_samples = int(header[1])
            dims = int(header[2])
            weights = np.array([float(w) for w in header[3 : 3 + dims]], dtype=np.float64)
            rows = [[float(v) for v in line.split()] for line in handle if line.strip()]
        raw = np.array(rows, dtype=np.float64).reshape(-1, dims)
        features = raw * weights
        if features.shape[0] == 0:
            labels = np.zeros(0, dtype=int)
        else:
            labels = DBSCAN(eps=eps, min_samples=min_samples).fit(features).labels_
        with open(path[: -len(".txt")] + ".labels", "w", encoding="ascii") as out:
            out.write("".join(f"{int(v)}\n" for v in labels))
    print("sklearn", __import__("sklearn").__version__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
