#!/usr/bin/env bash
# usvt-launch's exit status on small shell stages: a used-up restart budget or a failure under `restart: never`
# stops the pipeline and exits 1 naming the stage; Ctrl-C (SIGINT) or SIGTERM before the --exit-when stage
# finished exits 130; the --exit-when stage's own status otherwise; 0 when every stage finished or a run without
# --exit-when is stopped; no stage outlives the launcher. Then random stage mixes (fixed seed) checked against the same rules.
# Usage: exit_codes.sh BUILD_DIR SOURCE_DIR DOMAIN_ID [RANDOM_CASES]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; random_cases=${4:-8}
launch="$build/services/tools/launch/usvt-launch"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

# A stage's shell command: it marks its start (one file per process), then behaves as told.
#   run: until stopped; ok: exit 0 after 1.5 s; fail:K: exit K; kill: dies of SIGKILL; stubborn: ignores SIGTERM.
stage_command() {
  local name=$1 behaviour=$2 mark="touch $work/marks/$1.\$\$"
  case $behaviour in
    run) echo "$mark; exec sleep 60" ;;
    ok) echo "$mark; sleep 1.5; exit 0" ;;
    fail:*) echo "$mark; exit ${behaviour#fail:}" ;;
    kill) echo "$mark; kill -9 \$\$" ;;
    stubborn) echo "trap '' TERM; $mark; while :; do sleep 0.05; done" ;;
  esac
}

# write_pipeline FILE BUDGET NAME:BEHAVIOUR:POLICY...
write_pipeline() {
  local file=$1 budget=$2 names=() item
  shift 2
  for item in "$@"; do names+=("${item%%:*}"); done
  {
    echo "launch:"
    echo "  order: [$(IFS=,; echo "${names[*]}")]"
    echo "  stop_timeout_s: 2"
    echo "  restart_backoff_s: 0.05"
    echo "  restart_backoff_max_s: 0.05"
    echo "  max_restarts: $budget"
    echo "  health_period_s: 0"
    echo "  stages:"
    for item in "$@"; do
      local name=${item%%:*} rest=${item#*:} policy=${item##*:}
      local behaviour=${rest%:*}
      echo "    $name: {command: [/bin/sh, -c, \"$(stage_command "$name" "$behaviour")\"], restart: $policy}"
    done
  } >"$file"
}

# running PID: the process exists and is not a zombie (killed, not yet reaped by its new parent), within 1 s.
running() {
  local deadline=$((SECONDS + 1)) state
  while [ $SECONDS -le $deadline ]; do
    state=$(awk '{ print $3 }' "/proc/$1/stat" 2>/dev/null) || return 1
    [ "$state" = Z ] || [ -z "$state" ] && return 1
    sleep 0.05
  done
  return 0
}

# wait_bounded PID SECONDS: the process's exit status; SIGKILL (and status 124) if it outlives SECONDS.
wait_bounded() {
  local pid=$1 deadline=$((SECONDS + $2))
  while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.05; done
  if kill -0 "$pid" 2>/dev/null; then
    kill -9 "$pid"
    wait "$pid" 2>/dev/null || true
    return 124
  fi
  wait "$pid"
}

# run_case NAME EXPECTED_CODES SIGNAL EXIT_WHEN EXPECTED_TEXT BUDGET STAGE...
#   EXPECTED_CODES: codes separated by '|'; SIGNAL: none, INT or TERM, sent once every stage has started; INT2:
#   a second SIGINT once the launcher is stopping.
run_case() {
  local name=$1 expected=$2 sig=$3 exit_when=$4 text=$5 budget=$6
  shift 6
  rm -rf "$work/marks" && mkdir -p "$work/marks"
  write_pipeline "$work/$name.yaml" "$budget" "$@"
  local args=(--dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" --log-level info)
  [ -n "$exit_when" ] && args+=(--exit-when "$exit_when")
  local t0 rc=0
  t0=$(date +%s%N)
  "$launch" "$work/$name.yaml" "${args[@]}" 2>"$work/$name.log" &
  local pid=$!
  if [ "$sig" != none ]; then
    # Wait for every stage's start mark (an event: the files appear), at most 15 s.
    local deadline=$((SECONDS + 15))
    while [ "$(ls "$work/marks" | wc -l)" -lt $# ] && [ $SECONDS -lt $deadline ]; do sleep 0.05; done
    kill -s "${sig%2}" "$pid"
    if [ "$sig" = INT2 ]; then
      until grep -q "signal SIGINT: stopping" "$work/$name.log" || [ $SECONDS -ge $deadline ]; do sleep 0.05; done
      kill -s INT "$pid"
    fi
  fi
  wait_bounded "$pid" 30 || rc=$?
  local took_ms=$((($(date +%s%N) - t0) / 1000000)) mark alive=""
  for mark in "$work"/marks/*; do
    [ -e "$mark" ] && running "${mark##*.}" && alive+=" ${mark##*/}"
  done
  if [[ "|$expected|" != *"|$rc|"* ]]; then
    echo "FAIL: $name: usvt-launch exited $rc, expected $expected (after $took_ms ms)"
    cat "$work/$name.yaml" "$work/$name.log"
    failures=$((failures + 1))
  elif [ -n "$alive" ]; then
    echo "FAIL: $name: stages still running after usvt-launch exited:$alive"
    for mark in $alive; do kill -9 "${mark##*.}" 2>/dev/null || true; done
    failures=$((failures + 1))
  elif [ -n "$text" ] && ! grep -q -- "$text" "$work/$name.log"; then
    echo "FAIL: $name: exit $rc but the log does not say \"$text\""
    cat "$work/$name.log"
    failures=$((failures + 1))
  else
    echo "ok: $name: exit $rc in $took_ms ms"
  fi
}

run_case budget_used_up 1 none "" "stage 'b' failed (exit 3, restart budget of 1 used up)" 1 \
  a:run:on-failure b:fail:3:on-failure
run_case budget_used_up_exit_when 1 none a "stage 'b' failed (killed by SIGKILL, restart budget of 0 used up)" \
  0 a:run:on-failure b:kill:on-failure
run_case never_restarted_failure 1 none a "stage 'b' failed (exit 4, restart: never)" 2 \
  a:run:on-failure b:fail:4:never
run_case exit_when_stage_fails 5 none a "stage 'a' failed (exit 5, restart: never)" 0 \
  a:fail:5:never b:run:on-failure
run_case ctrl_c_before_the_end 130 INT a "stopped on request before stage 'a' finished" 0 \
  a:run:on-failure b:run:on-failure
run_case sigterm_before_the_end 130 TERM a "stopped on request before stage 'a' finished" 0 \
  a:run:on-failure b:run:on-failure
run_case ctrl_c_without_exit_when 0 INT "" "stopped on request" 0 a:run:on-failure b:run:on-failure
# A second Ctrl-C while a stage ignores SIGTERM: exit at once (before the 2 s stop timeout), no stage left.
run_case second_ctrl_c 130 INT2 a "stopped on request before stage 'a' finished" 0 \
  a:run:on-failure b:stubborn:on-failure
run_case normal_completion_exit_when 0 none a "stage 'a' finished (exit 0)" 0 a:ok:never b:run:on-failure
run_case normal_completion_all_done 0 none "" "every stage finished" 0 a:ok:never b:ok:on-failure

# Random mixes: the expected codes follow from the rules above. Failing stages fail at once, "ok" ones after
# 1.5 s, so a failure always comes before a clean exit.
RANDOM=26
behaviours=(run ok fail:2 fail:3 kill)
policies=(never on-failure always)
for ((i = 1; i <= random_cases; i++)); do
  budget=$((RANDOM % 2)); n=$((2 + RANDOM % 2)); stages=(); codes=(); failed=(); running=0
  for ((k = 0; k < n; k++)); do
    b=${behaviours[$((RANDOM % 5))]}; p=${policies[$((RANDOM % 3))]}
    [ "$b" = ok ] && [ "$p" = always ] && p=on-failure  # its budget would run out at the time others end
    stages+=("s$k:$b:$p")
    case $b in fail:*) code=${b#fail:} ;; kill) code=137 ;; *) code=0 ;; esac
    codes+=("$code")
    if [ "$b" = run ]; then running=1; failed+=(0)
    elif [ "$b" = ok ]; then failed+=(0)
    else failed+=(1); fi
  done
  exit_when=""; [ $((RANDOM % 2)) -eq 1 ] && exit_when="s$((RANDOM % n))"
  expected=""; sig=none
  for ((k = 0; k < n; k++)); do
    [ "${failed[$k]}" -eq 1 ] || continue
    if [ "s$k" = "$exit_when" ] && [ "${codes[$k]}" -ne 0 ]; then expected+="|${codes[$k]}"; else expected+="|1"; fi
  done
  expected=${expected#|}
  if [ -z "$expected" ]; then
    if [ -n "$exit_when" ]; then
      b=${stages[${exit_when#s}]#*:}; b=${b%:*}
      if [ "$b" = run ]; then expected=130; sig=INT; else expected=0; fi
    elif [ $running -eq 1 ]; then expected=0; sig=INT
    else expected=0; fi
  fi
  run_case "random_$i" "$expected" "$sig" "$exit_when" "" "$budget" "${stages[@]}"
done
[ $failures -eq 0 ] || { echo "FAIL: $failures case(s)"; exit 1; }
echo "usvt-launch exit codes: every case as expected"
