#!/usr/bin/env bash
# AP50 of a detect backend per sequence and pooled per split of a simulator suite, plus the error breakdown of
# diagnose_detections.py. Writes OUT/<split>/<seq>.txt (detections) and OUT/<split>.{eval,diag}.txt.
#
#   usvt-sim --suite standard --seed 1 --frames 60 --out ROOT        (one suite), or
#   make_seed_suites.sh ROOT BUILD_DIR                                  (seeds 1-5 joined; adds per-condition pools)
#   eval_classic_suite.sh ROOT BUILD_DIR OUT [CONFIG.yaml] [BACKEND]
#
# BUILD_DIR holds services/detect/usvt-detect and services/tools/eval/usvt-eval; CONFIG defaults to
# deploy/config/detect.yaml of this checkout, BACKEND to classic. PYTHON: a python3 with numpy (default python3).
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 ROOT BUILD_DIR OUT [CONFIG.yaml] [BACKEND]" >&2
  exit 2
fi
root=$1
build=$2
out=$3
here=$(cd "$(dirname "$0")" && pwd)
config=${4:-$here/../../../deploy/config/detect.yaml}
backend=${5:-classic}
detect=$build/services/detect/usvt-detect
eval_tool=$build/services/tools/eval/usvt-eval
for tool in "$detect" "$eval_tool"; do
  [[ -x $tool ]] || { echo "$0: $tool not built" >&2; exit 2; }
done
for split in train test; do
  split_dir=$root/images/$split
  [[ -d $split_dir ]] || { echo "$0: no split folder $split_dir" >&2; exit 2; }
  mkdir -p "$out/$split"
  seqs=()
  for seq_dir in "$split_dir"/*/; do
    seq=$(basename "$seq_dir")
    seqs+=("$seq")
    "$detect" --images "$seq_dir" --backend "$backend" --config "$config" --out "$out/$split/$seq.txt" \
      --log-level warn | sed "s/^/$seq: /"
  done
  {
    for seq in "${seqs[@]}"; do
      echo "== $seq"
      "$eval_tool" det --gt "$root" --split "$split" --det "$out/$split" --seqs "$seq" --class-agnostic
    done
    # Sequences named s<seed>-<name> (make_seed_suites.sh): each condition pooled over its seeds.
    conditions=$(printf '%s\n' "${seqs[@]}" | sed -n 's/^s[0-9][0-9]*-//p' | sort -u)
    for condition in $conditions; do
      echo "== $condition, all seeds"
      "$eval_tool" det --gt "$root" --split "$split" --det "$out/$split" --class-agnostic \
        --seqs "$(printf '%s\n' "${seqs[@]}" | grep -- "-$condition\$" | paste -sd, -)"
    done
    echo "== pooled $split"
    "$eval_tool" det --gt "$root" --split "$split" --det "$out/$split" --class-agnostic
  } > "$out/$split.eval.txt"
  "${PYTHON:-python3}" "$here/diagnose_detections.py" --gt "$root" --split "$split" --det "$out/$split" \
    > "$out/$split.diag.txt"
done
