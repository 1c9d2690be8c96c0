#!/usr/bin/env python3
"""Checks usvt-detect --classes model output on the darknet test photos: the classes each photo shows and,
for dog.jpg, where they are.

    check_photo_detections.py DET.txt PHOTO_DIR

DET.txt rows: frame,-1,left,top,width,height,score,class id,-1,-1,class name; frame k is the k-th photo of
PHOTO_DIR in name order (usvt-detect numbers unnumbered files that way). Exit 0 when every expectation
holds, 1 (with each miss printed) when one does not, 2 on bad input.
"""

import os
import sys

MIN_SCORE = 0.3
MIN_IOU = 0.5
# What each photo shows (classes a COCO detector should find at MIN_SCORE or above).
EXPECTED_CLASSES = {
    "dog.jpg": {"dog", "bicycle", "truck"},
    "eagle.jpg": {"bird"},
    "giraffe.jpg": {"giraffe", "zebra"},
    "horses.jpg": {"horse"},
    "kite.jpg": {"kite", "person"},
    "person.jpg": {"person", "dog", "horse"},
}
# dog.jpg (768x576): the objects' boxes as x1, y1, x2, y2, read off the photo.
EXPECTED_BOXES = {
    "dog.jpg": [("dog", (130, 220, 315, 540)), ("bicycle", (120, 125, 570, 430)), ("truck", (470, 80, 690, 170))],
}


def iou(a, b):
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def read_rows(path):
    rows = {}
    with open(path) as f:
        for line_no, line in enumerate(f, 1):
            parts = line.strip().split(",")
            if len(parts) != 11:
                raise ValueError(f"{path}:{line_no}: {len(parts)} columns, expected 11 (--classes model)")
            frame = int(parts[0])
            left, top, w, h, score = (float(v) for v in parts[2:7])
            rows.setdefault(frame, []).append((parts[10], score, (left, top, left + w, top + h)))
    return rows


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        rows = read_rows(sys.argv[1])
        photos = sorted(p for p in os.listdir(sys.argv[2]) if p.lower().endswith((".jpg", ".jpeg", ".png")))
    except (OSError, ValueError) as e:
        print(f"check_photo_detections: {e}", file=sys.stderr)
        return 2
    misses = []
    checked = 0
    for frame, photo in enumerate(photos, 1):
        dets = [d for d in rows.get(frame, []) if d[1] >= MIN_SCORE]
        found = {d[0] for d in dets}
        for cls in sorted(EXPECTED_CLASSES.get(photo, set())):
            checked += 1
            if cls not in found:
                misses.append(f"{photo}: no {cls} at score >= {MIN_SCORE} (found: {', '.join(sorted(found))})")
        for cls, box in EXPECTED_BOXES.get(photo, []):
            checked += 1
            best = max((iou(d[2], box) for d in dets if d[0] == cls), default=0.0)
            if best < MIN_IOU:
                misses.append(f"{photo}: {cls} expected at {box}, best IoU {best:.2f} < {MIN_IOU}")
            else:
                print(f"{photo}: {cls} at IoU {best:.2f}")
    if checked == 0:
        print("check_photo_detections: none of the expected photos is in the folder", file=sys.stderr)
        return 2
    for m in misses:
        print(m)
    print(f"{checked - len(misses)} of {checked} expectations hold")
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main())
