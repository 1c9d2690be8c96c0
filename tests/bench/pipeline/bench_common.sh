# Shared by the pipeline benchmark scripts (sourced): the configuration folder and the simulated sequence.
# Needs $src (source tree), $work (scratch folder) and $build (build folder).

# Prints the configuration folder to use: deploy/config, or a copy with the detector's camera-motion estimate
# switched off when NO_MOTION is set.
bench_config_dir() {
  if [ -z "${NO_MOTION:-}" ]; then
    echo "$src/deploy/config"
    return
  fi
  cp -r "$src/deploy/config" "$work/config"
  sed -i 's/^    enabled: true               # publish FrameDetections.motion/    enabled: false              # publish FrameDetections.motion/' "$work/config/detect.yaml"
  grep -q "enabled: false" "$work/config/detect.yaml" || { echo "could not switch motion off" >&2; exit 1; }
  echo "$work/config"
}

# bench_simulate FRAMES WIDTHxHEIGHT: writes wide_river_day_clear (seed 7) into $work/data, prints its name.
bench_simulate() {
  "$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames "$1" --width "${2%x*}" \
    --height "${2#*x}" --seed 7 --out "$work/data" --quiet >/dev/null
  ls "$work/data/images/"*/ | head -1
}

# calc EXPR: EXPR (numbers, + - * / and parentheses) evaluated in floating point by awk, 9 decimals.
calc() { awk "BEGIN { printf \"%.9f\\n\", $1 }"; }
