"""Flattens TrackEval-style results (res[seq][cls][metric][field], COMBINED_SEQ, cls_comb_*) to sorted lines
"<class>|<sequence>|<field> <value>" (arrays as "<field>[k]"), the format of data/*/expected.txt.

Usage: flatten_trackeval_json.py RESULTS_JSON OUT_TXT
"""
import json
import sys


def main():
    res = json.load(open(sys.argv[1]))
    lines = []
    for seq, per_class in res.items():
        for cls, metrics in per_class.items():
            where = ('COMBINED_SEQ', cls) if seq == 'COMBINED_SEQ' else (seq, cls)
            if cls.startswith('cls_comb'):
                where = ('COMBINED_SEQ', cls)
            for metric, fields in metrics.items():
                for name, value in fields.items():
                    if name == 'Frames':
                        continue
                    if isinstance(value, list):
                        for k, v in enumerate(value):
                            lines.append('%s|%s|%s[%d] %r' % (where[1], where[0], name, k, float(v)))
                    else:
                        lines.append('%s|%s|%s %r' % (where[1], where[0], name, float(value)))
    with open(sys.argv[2], 'w') as f:
        f.write('\n'.join(sorted(lines)) + '\n')


if __name__ == '__main__':
    main()
