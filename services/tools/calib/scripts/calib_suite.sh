#!/usr/bin/env bash
# Simulates every scenario of a table (services/tools/calib/scenarios/*.txt) without images, runs usvt-calib
# on each against the known truth and prints one row per sequence and the counts within 0.5 deg / 0.1 m / 5 ms.
#
#   calib_suite.sh TABLE BUILD_DIR OUT [usvt-calib options...]
#
# OUT keeps the sequences (OUT/sN) and each run's output (OUT/runs/N.txt); existing sequences are reused.
# With PERTURBED_PRIOR=1 each sequence's association prior is its true extrinsic turned by 2 deg about the
# axis (0.3, 1, 0.2) and moved by (0.2, -0.1, 0.2) m (OUT/sN/prior.yaml, passed as --association-prior), the
# "perturbed" rows of docs/calibration.md (with --instances associate or --boxes det).
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 TABLE BUILD_DIR OUT [usvt-calib options...]" >&2
  exit 2
fi
table=$1
build=$2
out=$3
shift 3
sim=$build/services/tools/sim/usvt-sim
calib=$build/services/tools/calib/usvt-calib
for tool in "$sim" "$calib"; do
  [[ -x $tool ]] || { echo "$0: $tool not built" >&2; exit 2; }
done
[[ -f $table ]] || { echo "$0: no scenario table $table" >&2; exit 2; }
mkdir -p "$out/runs"
printf '| # | preset | seed | s | offset [ms] | mount [m] | rot [deg] | trans [m] | offset err [ms] | jackknife sd [m] | targets |\n'
printf '|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---:|\n'
rows=0 rot_ok=0 trans_ok=0 offset_ok=0 all_ok=0
while read -r n preset seed duration offset mount; do
  [[ -z $n || $n == \#* ]] && continue
  dir=$out/s$n
  if [[ ! -d $dir/data/radar/c$n ]]; then
    mkdir -p "$dir"
    printf 'preset: %s\nname: c%s\nseed: %s\nduration_s: %s\nradar:\n  time_offset_ms: %s\n  offset_in_calibration: false\n  mount_offset_m: [%s]\n' \
      "$preset" "$n" "$seed" "$duration" "$offset" "$mount" > "$dir/scenario.yaml"
    "$sim" --scenario "$dir/scenario.yaml" --out "$dir/data" --no-images --log-level warn > /dev/null
  fi
  prior=()
  if [[ ${PERTURBED_PRIOR:-0} == 1 ]]; then
    python3 - "$dir/data/calib/c$n.yaml" "$dir/prior.yaml" <<'PY'
import math, re, sys
text = open(sys.argv[1]).read()
m = re.search(r"radar_to_camera: \[([^\]]*)\]", text)
t = [float(v) for v in m.group(1).split(",")]
axis = (0.3, 1.0, 0.2)
n = math.sqrt(sum(a * a for a in axis))
x, y, z = (a / n for a in axis)
c, s, v = math.cos(math.radians(2.0)), math.sin(math.radians(2.0)), 1.0 - math.cos(math.radians(2.0))
r = [[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
     [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
     [z * x * v - y * s, z * y * v + x * s, c + z * z * v]]
shift = (0.2, -0.1, 0.2)
p = [r[i] + [shift[i]] for i in range(3)] + [[0.0, 0.0, 0.0, 1.0]]
m4 = [t[4 * i:4 * i + 4] for i in range(4)]
out = [sum(p[i][k] * m4[k][j] for k in range(4)) for i in range(4) for j in range(4)]
open(sys.argv[2], "w").write(text.replace(m.group(0), "radar_to_camera: [" + ", ".join(repr(v) for v in out) + "]"))
PY
    prior=(--association-prior "$dir/prior.yaml")
  fi
  run=$out/runs/$n.txt
  "$calib" --dataset "$dir/data" --seq "c$n" --truth "$dir/data/calib/c$n.yaml" --truth-offset-ms "$offset" \
    --log-level error "${prior[@]}" "$@" > "$run" 2>&1 || true
  rows=$((rows + 1))
  line=$(grep '^against' "$run" || true)
  if [[ -z $line ]]; then
    printf '| %s | %s | %s | %s | %s | [%s] | refused: %s | | | | |\n' "$n" "$preset" "$seed" "$duration" "$offset" \
      "$mount" "$(grep -m1 '\[error\]' "$run" | sed 's/^.*\[error\] //')"
    continue
  fi
  read -r rot trans off <<< "$(awk '{print $4, $7, $11}' <<< "$line")"
  sd=$(sed -n 's/^uncertainty (.*norm \([0-9.]*\)).*/\1/p' "$run")
  targets=$(sed -n 's/^uncertainty (jackknife over \([0-9]*\) targets.*/\1/p' "$run")
  read -r r t o <<< "$(awk -v r="$rot" -v t="$trans" -v o="$off" \
    'BEGIN {print (r < 0.5), (t < 0.1), (o < 5 && o > -5)}')"
  rot_ok=$((rot_ok + r)) trans_ok=$((trans_ok + t)) offset_ok=$((offset_ok + o))
  all_ok=$((all_ok + (r & t & o)))
  printf '| %s | %s | %s | %s | %s | [%s] | %s | %s | %s | %s | %s |\n' "$n" "$preset" "$seed" "$duration" "$offset" \
    "$mount" "$rot" "$trans" "$off" "${sd:--}" "${targets:--}"
done < "$table"
echo
echo "rotation < 0.5 deg: $rot_ok / $rows, translation < 0.1 m: $trans_ok / $rows, offset < 5 ms: $offset_ok / $rows," \
  "all three: $all_ok / $rows"
