#!/usr/bin/env python3
"""Error breakdown of a detector on MOT-style sequences, per sequence: where the AP is lost.

  usage: diagnose_detections.py --gt ROOT --split SPLIT --det DIR [--seqs a,b] [--score 0.1]

ROOT/images/SPLIT/<seq>/gt/gt.txt rows `frame,id,left,top,width,height,flag,class,visibility`; DIR/<seq>.txt
rows `frame,-1,left,top,width,height,score,...`. Class-agnostic. Per frame, detections at or above --score are
matched greedily by descending score to the unmatched ground-truth box of highest IoU. Columns:

  gt, det          boxes (det: at or above --score)
  R50              recall at IoU >= 0.5 (what AP50 can reach at most)
  R10              recall at IoU >= 0.1: found, however badly placed
  loc              share of the R10 matches that miss IoU 0.5 (localisation errors)
  FP/frame         detections matching no ground truth at IoU 0.1 (false alarms) per frame
  dup              detections overlapping an already matched ground truth (IoU >= 0.1): split / duplicate boxes
  h, w, bottom     medians over R10 matches of det/gt height and width ratio, and (det bottom - gt bottom) / gt height
  gt h px          median ground-truth height (pixels), and the share of boxes under 20 px high
  miss h px        median height of the ground-truth boxes not found at IoU 0.1
  tall/short/...   the R10 matches that miss IoU 0.5, by kind: det/gt height > 1.4 (tall) or < 0.7 (short),
                   else width > 1.4 (wide) or < 0.7 (narrow), else shifted
"""
import argparse
import os
import sys
from collections import defaultdict

import numpy as np


def read_rows(path, min_cols):
    rows = defaultdict(list)
    with open(path) as f:
        for line_no, line in enumerate(f, 1):
            parts = line.strip().split(",")
            if len(parts) < min_cols:
                if line.strip():
                    print(f"{path}:{line_no}: fewer than {min_cols} fields, skipped", file=sys.stderr)
                continue
            try:
                values = [float(v) for v in parts[:9]]
            except ValueError:
                print(f"{path}:{line_no}: not numeric, skipped", file=sys.stderr)
                continue
            rows[int(values[0])].append(values)
    return rows


def iou_matrix(a, b):
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ax2, ay2 = a[:, 0] + a[:, 2], a[:, 1] + a[:, 3]
    bx2, by2 = b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]
    iw = np.clip(np.minimum(ax2[:, None], bx2[None]) - np.maximum(a[:, 0, None], b[None, :, 0]), 0, None)
    ih = np.clip(np.minimum(ay2[:, None], by2[None]) - np.maximum(a[:, 1, None], b[None, :, 1]), 0, None)
    inter = iw * ih
    union = (a[:, 2] * a[:, 3])[:, None] + (b[:, 2] * b[:, 3])[None] - inter
    return inter / np.maximum(union, 1e-9)


def localisation_error(h_ratio, w_ratio):
    """Kind of a match at IoU 0.1 that misses 0.5, by the det/gt height ratio first, then the width ratio."""
    if h_ratio > 1.4:
        return "tall"
    if h_ratio < 0.7:
        return "short"
    if w_ratio > 1.4:
        return "wide"
    if w_ratio < 0.7:
        return "narrow"
    return "shifted"


def diagnose(gt_path, det_path, score_min):
    gt = read_rows(gt_path, 6)
    det = read_rows(det_path, 7) if os.path.exists(det_path) else {}
    s = defaultdict(float)
    h_ratio, w_ratio, bottom, gt_h, miss_h = [], [], [], [], []
    frames = sorted(set(gt) | set(det))
    for frame in frames:
        g = [r[2:6] for r in gt.get(frame, []) if r[6] != 0]
        d = sorted([r for r in det.get(frame, []) if r[6] >= score_min], key=lambda r: -r[6])
        d_boxes = [r[2:6] for r in d]
        s["gt"] += len(g)
        s["det"] += len(d)
        gt_h.extend(b[3] for b in g)
        iou = iou_matrix(d_boxes, g)
        taken = [False] * len(g)
        for i in range(len(d)):
            if len(g) == 0:
                s["fp"] += 1
                continue
            free = [j for j in range(len(g)) if not taken[j]]
            best = max(free, key=lambda j: iou[i, j]) if free else None
            if best is not None and iou[i, best] >= 0.1:
                taken[best] = True
                s["r10"] += 1
                if iou[i, best] >= 0.5:
                    s["r50"] += 1
                gb, db = g[best], d_boxes[i]
                h_ratio.append(db[3] / gb[3])
                w_ratio.append(db[2] / gb[2])
                if iou[i, best] < 0.5:
                    s[localisation_error(db[3] / gb[3], db[2] / gb[2])] += 1
                bottom.append(((db[1] + db[3]) - (gb[1] + gb[3])) / gb[3])
            elif iou[i].max() >= 0.1:
                s["dup"] += 1
            else:
                s["fp"] += 1
        miss_h.extend(g[j][3] for j in range(len(g)) if not taken[j])
    n = max(s["gt"], 1)
    med = lambda v: float(np.median(v)) if v else float("nan")
    return {
        "gt": int(s["gt"]), "det": int(s["det"]), "R50": s["r50"] / n, "R10": s["r10"] / n,
        "loc": (s["r10"] - s["r50"]) / max(s["r10"], 1), "FP/frame": s["fp"] / max(len(frames), 1),
        "dup": int(s["dup"]), "h": med(h_ratio), "w": med(w_ratio), "bottom": med(bottom),
        "gt h px": med(gt_h), "gt<20px": float(np.mean(np.asarray(gt_h) < 20)) if gt_h else float("nan"),
        "miss h px": med(miss_h),
        "tall/short/wide/narrow/shifted": "/".join(
            str(int(s[k])) for k in ("tall", "short", "wide", "narrow", "shifted")),
    }


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--gt", required=True)
    parser.add_argument("--split", required=True)
    parser.add_argument("--det", required=True)
    parser.add_argument("--seqs", default="")
    parser.add_argument("--score", type=float, default=0.1)
    args = parser.parse_args(argv[1:])
    split_dir = os.path.join(args.gt, "images", args.split)
    if not os.path.isdir(split_dir):
        print(f"diagnose_detections.py: no split folder {split_dir}", file=sys.stderr)
        return 2
    seqs = [s for s in args.seqs.split(",") if s] or sorted(os.listdir(split_dir))
    cols = ["gt", "det", "R50", "R10", "loc", "FP/frame", "dup", "h", "w", "bottom", "gt h px", "gt<20px",
            "miss h px", "tall/short/wide/narrow/shifted"]
    print("| sequence | " + " | ".join(cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    for seq in seqs:
        r = diagnose(os.path.join(split_dir, seq, "gt", "gt.txt"), os.path.join(args.det, seq + ".txt"),
                     args.score)
        cells = [f"{r[c]:.2f}" if isinstance(r[c], float) else str(r[c]) for c in cols]
        print(f"| {seq} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
