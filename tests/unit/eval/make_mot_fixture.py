"""Writes a random, tie-heavy MOT-challenge gt root and tracker folder for evaluation parity tests.

Usage: make_mot_fixture.py OUT_DIR SEED [--scheme mot17|usvtrack] [--base 0|1] [--sequences N] [--frames N]
       [--objects N]
Layout written: OUT_DIR/gt/<seq>/{seqinfo.ini,gt/gt.txt} and OUT_DIR/tracker/<seq>.txt.
Boxes sit on a coarse integer grid so that equal IoUs (assignment ties) are common; the data has gaps, id
switches, empty frames, duplicated tracker boxes, zero-marked gt rows, distractor classes (mot17) or wrong tracker
classes (usvtrack), and occasionally an empty tracker or gt file.
"""
import argparse
import os
import random


def box(rng):
    return [rng.randint(0, 12) * 5, rng.randint(0, 8) * 5, rng.randint(1, 6) * 5, rng.randint(1, 6) * 5]


def jitter(rng, b):
    if rng.random() < 0.4:
        return list(b)
    return [b[0] + rng.choice([-5, 0, 5, 2.5]), b[1] + rng.choice([-5, 0, 5]), max(1, b[2] + rng.choice([-5, 0, 5])),
            max(1, b[3] + rng.choice([-5, 0, 5, 0.5]))]


def fmt(v):
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def make_sequence(rng, frames, objects, scheme, base):
    if scheme == 'mot17':
        main_classes = [1] * 8 + [2, 7, 8, 12, 3, 4, 6, 13]
    else:
        main_classes = [base, base + 1, base + 2]
    gt_rows, tr_rows = [], []
    next_tracker_id = rng.randint(1, 4)
    empty_tracker = rng.random() < 0.06
    empty_gt = rng.random() < 0.04
    for obj in range(objects):
        gid = obj * 3 + rng.randint(1, 3)
        cls = rng.choice(main_classes)
        start = rng.randint(1, frames)
        end = min(frames, start + rng.randint(0, frames))
        b = box(rng)
        tid = next_tracker_id
        next_tracker_id += rng.randint(1, 3)
        zero_marked_track = rng.random() < 0.08
        for f in range(start, end + 1):
            if rng.random() < 0.1:
                continue  # gap in gt
            b = jitter(rng, b) if rng.random() < 0.5 else b
            active = 0 if (zero_marked_track or rng.random() < 0.03) else 1
            gt_rows.append((f, gid, b, active, cls, rng.choice([0.0, 0.5, 1.0])))
            if rng.random() < 0.15:
                continue  # missed by the tracker
            if rng.random() < 0.05:  # id switch
                tid = next_tracker_id
                next_tracker_id += 1
            tcls = cls
            if scheme != 'mot17' and rng.random() < 0.1:
                tcls = rng.choice(main_classes)
            if scheme == 'mot17':
                tcls = -1
            tr_rows.append((f, tid, jitter(rng, b), round(rng.random(), 3), tcls))
            if rng.random() < 0.05:  # duplicate box under another id: an exact tie
                tr_rows.append((f, next_tracker_id, list(tr_rows[-1][2]), 0.5, tcls))
                next_tracker_id += 1
    for f in range(1, frames + 1):
        for _ in range(rng.choice([0, 0, 0, 1, 2])):  # false positives
            tcls = -1 if scheme == 'mot17' else rng.choice(main_classes)
            tr_rows.append((f, next_tracker_id, box(rng), round(rng.random(), 3), tcls))
            next_tracker_id += 1
    rng.shuffle(gt_rows)
    gt_rows.sort(key=lambda r: r[0] if rng.random() < 0.9 else 0)
    tr_rows.sort(key=lambda r: r[0])
    if empty_tracker:
        tr_rows = []
    if empty_gt:
        gt_rows = []
    gt_text = ''.join('%d,%d,%s,%d,%d,%s\n' % (r[0], r[1], ','.join(fmt(v) for v in r[2]), r[3], r[4], fmt(r[5]))
                      for r in gt_rows)
    tr_text = ''.join('%d,%d,%s,%s,%d,-1,-1\n' % (r[0], r[1], ','.join(fmt(v) for v in r[2]), fmt(r[3]), r[4])
                      for r in tr_rows)
    return gt_text, tr_text


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('out')
    parser.add_argument('seed', type=int)
    parser.add_argument('--scheme', default='mot17')
    parser.add_argument('--base', type=int, default=1)
    parser.add_argument('--sequences', type=int, default=3)
    parser.add_argument('--frames', type=int, default=0)
    parser.add_argument('--objects', type=int, default=0)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    for s in range(args.sequences):
        name = 'seq%02d' % s
        frames = args.frames or rng.randint(3, 40)
        objects = args.objects or rng.randint(1, 9)
        gt_text, tr_text = make_sequence(rng, frames, objects, args.scheme, args.base)
        os.makedirs(os.path.join(args.out, 'gt', name, 'gt'), exist_ok=True)
        os.makedirs(os.path.join(args.out, 'tracker'), exist_ok=True)
        with open(os.path.join(args.out, 'gt', name, 'seqinfo.ini'), 'w') as f:
            f.write('[Sequence]\nname=%s\nimDir=img1\nframeRate=30\nseqLength=%d\nimWidth=1920\nimHeight=1080\n'
                    'imExt=.jpg\n' % (name, frames))
        with open(os.path.join(args.out, 'gt', name, 'gt', 'gt.txt'), 'w') as f:
            f.write(gt_text)
        with open(os.path.join(args.out, 'tracker', name + '.txt'), 'w') as f:
            f.write(tr_text)


if __name__ == '__main__':
    main()
