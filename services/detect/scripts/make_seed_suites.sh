#!/usr/bin/env bash
# Several simulator suites, one per seed, joined into one dataset root for eval_classic_suite.sh: a
# condition's AP50 on one 60-frame scene is mostly that scene's (docs/detect.md), so tune and report over
# several seeds.
#
#   make_seed_suites.sh OUT BUILD_DIR [FRAMES] [SEED ...]     (defaults: 60 frames, seeds 1 2 3 4 5)
#
# Writes OUT/seed<N>/ (the suites) and OUT/images/<split>/s<N>-<sequence> (links to their sequences); an
# existing seed<N> folder is reused.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 OUT BUILD_DIR [FRAMES] [SEED ...]" >&2
  exit 2
fi
out=$1
build=$2
frames=${3:-60}
shift $(($# < 3 ? $# : 3))
seeds=("$@")
[[ ${#seeds[@]} -gt 0 ]] || seeds=(1 2 3 4 5)
sim=$build/services/tools/sim/usvt-sim
[[ -x $sim ]] || { echo "$0: $sim not built" >&2; exit 2; }
mkdir -p "$out/images/train" "$out/images/test"
out=$(cd "$out" && pwd)
for seed in "${seeds[@]}"; do
  suite=$out/seed$seed
  if [[ ! -d $suite/images ]]; then
    "$sim" --suite standard --seed "$seed" --frames "$frames" --out "$suite" --log-level warn | tail -n 1
  fi
  for split in train test; do
    for seq_dir in "$suite/images/$split"/*/; do
      ln -sfn "${seq_dir%/}" "$out/images/$split/s$seed-$(basename "$seq_dir")"
    done
  done
done
