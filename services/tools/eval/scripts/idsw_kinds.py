#!/usr/bin/env python3
"""Classifies a tracker's identity switches by what the switching track had been doing.

Usage: idsw_kinds.py GT_ROOT TRACKS_DIR [--list] [--encounters]
  GT_ROOT       a folder with <seq>/gt/gt.txt (a MOT split folder, e.g. DATA/images/train)
  TRACKS_DIR    MOT result files named <seq>.txt
  --encounters  also split the counts into switches of encounter boats and of the others (simulated
                sequences: the ids after ships + boats + vessels + moored in <seq>/usvt-sim.yaml)

Matching as CLEAR MOT does it (IoU >= 0.5, the previous pair preferred, then by IoU; greedy instead of
Hungarian, which gives the same counts on the suites measured in docs/fusion.md). A switch is counted when
a gt object's matched track id changes; its kind names the old track:
  old-gone       the old track is not output in that frame (ended, or lost and not yet back)
  old-alive-off  the old track is output but matched to nothing (its box is beside the object)
  swap           the old track is output and matched to another object
and the new one: newborn (first output fewer than 30 frames before) or existing.
"""
import collections
import os
import sys


def load(path, gt):
    frames = collections.defaultdict(list)
    with open(path) as f:
        for line in f:
            fields = line.strip().split(',')
            if len(fields) < 6:
                continue
            if gt and len(fields) > 6 and float(fields[6]) == 0:
                continue  # not to be evaluated
            frames[int(float(fields[0]))].append((int(float(fields[1])), tuple(map(float, fields[2:6]))))
    return frames


def iou(a, b):
    w = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
    h = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    return inter / (a[2] * a[3] + b[2] * b[3] - inter)


def switches(gt_path, tracks_path):
    gt, tracks = load(gt_path, True), load(tracks_path, False)
    first_output = {}
    for frame in sorted(tracks):
        for tid, _ in tracks[frame]:
            first_output.setdefault(tid, frame)
    last = {}
    found = []
    for frame in sorted(gt):
        out = tracks.get(frame, [])
        pairs = sorted(((iou(gb, tb) + (1.0 if last.get(gid) == tid else 0.0), gid, tid)
                        for gid, gb in gt[frame] for tid, tb in out if iou(gb, tb) >= 0.5), reverse=True)
        used_gt, used_track, match = set(), set(), {}
        for _, gid, tid in pairs:
            if gid in used_gt or tid in used_track:
                continue
            used_gt.add(gid)
            used_track.add(tid)
            match[gid] = tid
        for gid, tid in match.items():
            old = last.get(gid)
            if old is not None and old != tid:
                if any(v == old for v in match.values()):
                    kind = 'swap'
                elif any(t == old for t, _ in out):
                    kind = 'old-alive-off'
                else:
                    kind = 'old-gone'
                kind += '/newborn' if frame - first_output[tid] < 30 else '/existing'
                found.append((frame, gid, old, tid, kind))
            last[gid] = tid
    return found


def encounter_ids(seq_dir):
    """The gt ids of the scripted encounter boats of a simulated sequence (usvt-sim.yaml's targets)."""
    counts, in_targets = {}, False
    with open(os.path.join(seq_dir, 'usvt-sim.yaml')) as f:
        for line in f:
            if not line.startswith(' '):
                in_targets = line.strip() == 'targets:'
            elif in_targets and ':' in line:
                key, value = (part.strip() for part in line.split(':', 1))
                counts[key] = value
    first = 1 + sum(int(counts.get(k, 0)) for k in ('ships', 'boats', 'vessels', 'moored'))
    return set(range(first, first + 2 * int(counts.get('encounters', 0))))


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    gt_root, tracks_dir = argv[1], argv[2]
    totals = collections.Counter()
    by_group = collections.Counter()
    for name in sorted(os.listdir(tracks_dir)):
        if not name.endswith('.txt'):
            continue
        gt_path = os.path.join(gt_root, name[:-4], 'gt', 'gt.txt')
        if not os.path.exists(gt_path):
            sys.exit(f'{gt_path}: no gt for {name}')
        twins = encounter_ids(os.path.join(gt_root, name[:-4])) if '--encounters' in argv else set()
        for frame, gid, old, new, kind in switches(gt_path, os.path.join(tracks_dir, name)):
            totals[kind] += 1
            by_group[('encounter boats' if gid in twins else 'others', kind)] += 1
            if '--list' in argv:
                print(f'{name} frame {frame} gt {gid}: track {old} -> {new} ({kind})')
    print(f'{sum(totals.values())} switches: ' + ', '.join(f'{k} {v}' for k, v in sorted(totals.items())))
    if '--encounters' in argv:
        for group in ('encounter boats', 'others'):
            kinds = {k: v for (g, k), v in by_group.items() if g == group}
            print(f'  {group}: {sum(kinds.values())}: ' + ', '.join(f'{k} {v}' for k, v in sorted(kinds.items())))


if __name__ == '__main__':
    main(sys.argv)
