# Shell helpers shared by the usvt-launch fault tests (sourced, not run). The sourcing script sets $work (its
# scratch directory: launch.log, logs/) before calling fail.

# fail MESSAGE: prints it, the launcher's log and the tail of every stage log, and exits 1.
fail() {
  echo "FAIL: $*"
  cat "$work/launch.log"
  for log in "$work"/logs/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 15 "$log"; }; done
  exit 1
}

# wait_bounded PID SECONDS [STOP]: the exit status; 124 if the process outlives SECONDS (then stopped with STOP,
# default SIGKILL).
wait_bounded() {
  local pid=$1 deadline=$((SECONDS + $2)) stop=${3:-kill -9}
  while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.05; done
  if kill -0 "$pid" 2>/dev/null; then
    $stop "$pid"
    wait "$pid" 2>/dev/null || true
    return 124
  fi
  wait "$pid"
}

# wait_for_spy SPY_PID LAUNCH_PID SECONDS: the spy's exit status; 124 (spy SIGKILLed) if it outlives SECONDS or
# the launcher exits first (a stage that cannot start ends the launcher at once).
wait_for_spy() {
  local deadline=$((SECONDS + $3))
  while kill -0 "$1" 2>/dev/null && kill -0 "$2" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.05; done
  sleep 0.2  # the spy may have been about to exit as the launcher did
  if kill -0 "$1" 2>/dev/null; then
    kill -9 "$1"
    wait "$1" 2>/dev/null || true
    return 124
  fi
  wait "$1"
}

# stop_launcher PID: Ctrl-C twice (the second SIGKILLs every stage still running: they are in their own process
# groups and would outlive a SIGKILLed launcher), then SIGKILL if it still runs.
stop_launcher() {
  local pid=$1 i
  for i in 1 2; do
    kill -INT "$pid" 2>/dev/null || return 0
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  done
  kill -9 "$pid" 2>/dev/null || true
}

# stage_pid STAGE: the pid of STAGE's first process, from the launcher's log.
stage_pid() {
  sed -n "s/.*started $1 (pid \([0-9]*\)).*/\1/p" "$work/launch.log" | head -1
}

# inject_fault FAULT PID: kill (SIGKILL) or stop (SIGSTOP, 5 s, SIGCONT).
inject_fault() {
  case $1 in
    kill) kill -9 "$2" ;;
    stop)
      kill -STOP "$2"
      sleep 5  # the fault itself: the stage stays stopped this long
      kill -CONT "$2"
      ;;
    *) fail "unknown fault '$1'" ;;
  esac
}

# fault_name FAULT: how the result lines name it.
fault_name() {
  case $1 in
    kill) echo SIGKILL ;;
    stop) echo "SIGSTOP 5 s" ;;
  esac
}

# summary_losses STAGE: the losses the launcher's summary shows for STAGE (", lost N (...)..." up to ", errors"),
# or fails when there is no summary line for it.
summary_losses() {
  local line
  line=$(grep -E "^  $1 +restarts" "$work/launch.log") || fail "no summary line for $1"
  line=${line#*, lost }
  echo "lost ${line%%, errors*}"
}

# summary_lost_total: the sum of every stage's `lost` and the tracker's frames missing at the end, as the
# launcher's summary shows them.
summary_lost_total() {
  sed -n '/usvt-launch: summary/,$p' "$work/launch.log" |
    awk '/^  [a-z]+ +restarts/ {
           if (match($0, /, lost [0-9]+/)) n += substr($0, RSTART + 7, RLENGTH - 7)
           if (match($0, /, [0-9]+ frames missing at the end/)) { s = substr($0, RSTART + 2); n += s + 0 } }
         END { print n + 0 }'
}
