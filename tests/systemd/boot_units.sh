#!/usr/bin/env bash
# Boots the units of deploy/systemd under a real systemd (PID 1 of a systemd-nspawn container) and checks what the
# boat relies on:
#   1. `deploy/install-systemd BUILD --enable` installs, enables and starts usvt.target;
#   2. every Type=notify stage becomes active (systemd got its READY=1) with its STATUS= line;
#   3. a stage killed with SIGKILL is restarted (Restart=on-failure), the others keep running;
#   4. a stage that stops sending WATCHDOG=1 (SIGSTOP) is killed by the watchdog after WatchdogSec= and restarted;
#      the stages left alone are never restarted (their WATCHDOG=1 keeps coming);
#   5. the journal holds systemd's lines and the stages' own log lines;
#   6. `systemctl stop usvt.target` stops every stage cleanly (SIGTERM, no SIGKILL, not failed).
# The container's OS is this machine's own: an overlay on its / (the stages find the libraries they were built
# against; every write goes to a scratch layer on a tmpfs, removed at the end), with a private network (loopback
# only: no DDS traffic meets the host's), a fresh machine id and a boot target that pulls in basic.target only
# (none of the host's own services). ingest replays a small simulated sequence in a loop and sync takes its
# calibration: /etc/usvt/ingest.yaml and sync.yaml are given as an operator would edit them before the install
# (install-systemd keeps them and puts the shipped ones beside them as .dist).
# Exits 77 (ctest: skipped) with the reason when this machine cannot run it: not root, no systemd-nspawn
# (apt-get install systemd-container), no overlayfs on /, or systemd does not boot in the container.
# Usage: boot_units.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "${1:?usage: boot_units.sh BUILD_DIR SOURCE_DIR}" && pwd)
src=$(cd "${2:?usage: boot_units.sh BUILD_DIR SOURCE_DIR}" && pwd)
stages=(ingest sync detect cluster track)
seq_name=wide_river_day_clear
data=/var/lib/usvt-boot-test/data   # inside the container

skip() { echo "SKIP: $*"; exit 77; }
say() { printf '[boot_units %(%H:%M:%S)T] %s\n' -1 "$*"; }

[ "$(id -u)" -eq 0 ] || skip "needs root (systemd-nspawn, an overlay mount)"
command -v systemd-nspawn >/dev/null || skip "systemd-nspawn is not installed (apt-get install systemd-container)"
[ -x /usr/lib/systemd/systemd ] || skip "no systemd on this machine (/usr/lib/systemd/systemd)"
command -v nsenter >/dev/null || skip "nsenter (util-linux) is not installed"
for s in "${stages[@]}"; do
  [ -x "$build/services/$s/usvt-$s" ] || { echo "FAIL: $build/services/$s/usvt-$s is not built"; exit 1; }
done
sim="$build/services/tools/sim/usvt-sim"
[ -x "$sim" ] || { echo "FAIL: $sim is not built"; exit 1; }

# What a killed earlier run left mounted (its owner process is gone): unmount it.
for stale in /var/tmp/usvt-boot-units.*; do
  [ -d "$stale" ] && mountpoint -q "$stale" || continue
  owner=$(cat "$stale/owner" 2>/dev/null || echo 0)
  if [ "$owner" = 0 ] || ! kill -0 "$owner" 2>/dev/null; then
    echo "unmounting $stale, left by an earlier run"
    umount "$stale/root" 2>/dev/null || umount -l "$stale/root" 2>/dev/null || true
    umount "$stale" 2>/dev/null || umount -l "$stale" || true
    rmdir "$stale" 2>/dev/null || true
  fi
done
work=$(mktemp -d /var/tmp/usvt-boot-units.XXXXXX)
root="$work/root"
nspawn_pid=""
leader=""
mounted=()
teardown() {
  local rc=$? i
  if [ -n "$nspawn_pid" ] && kill -0 "$nspawn_pid" 2>/dev/null; then
    kill -TERM "$nspawn_pid" 2>/dev/null || true   # nspawn asks the container's systemd to power off
    for i in $(seq 60); do kill -0 "$nspawn_pid" 2>/dev/null || break; sleep 0.5; done
    if kill -0 "$nspawn_pid" 2>/dev/null; then
      echo "the container did not power off in 30 s: killing it"
      [ -z "$leader" ] || kill -KILL "$leader" 2>/dev/null || true
      kill -KILL "$nspawn_pid" 2>/dev/null || true
    fi
    wait "$nspawn_pid" 2>/dev/null || true
  fi
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    umount "${mounted[$i]}" 2>/dev/null || umount -l "${mounted[$i]}" || true
  done
  rm -rf --one-file-system "$work"
  exit "$rc"
}
trap teardown EXIT
trap 'exit 130' INT TERM

# The scratch layer lives on a tmpfs: nothing the container writes reaches this machine's disk.
mount -t tmpfs -o mode=0755,size=2g usvt-boot-units "$work" || skip "cannot mount a tmpfs"
mounted+=("$work")
echo $$ >"$work/owner"
mkdir -p "$work/upper" "$work/overlay-work" "$root"
mount -t overlay usvt-boot-units -o "lowerdir=/,upperdir=$work/upper,workdir=$work/overlay-work" "$root" ||
  skip "cannot mount an overlay on / (overlayfs)"
mounted+=("$root")

# The container's own identity and boot target; no usvt files of this machine (an installed usvt, say).
rm -f "$root/etc/machine-id"
tr -d '-' </proc/sys/kernel/random/uuid >"$root/etc/machine-id"
rm -rf "$root/etc/usvt" "$root/var/lib/usvt" "$root"/etc/systemd/system/usvt* \
  "$root"/etc/systemd/system/*.wants/usvt* "$root"/usr/local/bin/usvt-*
cat >"$root/etc/systemd/system/usvt-boot-test.target" <<'EOF'
[Unit]
Description=usvt boot test: basic.target only; deploy/install-systemd starts usvt.target
Requires=basic.target
After=basic.target
AllowIsolate=yes
EOF

# A small simulated sequence for ingest to replay, and the configs an operator would have edited.
"$sim" --preset "$seq_name" --frames 60 --width 640 --height 360 --seed 7 --out "$root$data" --quiet >/dev/null
chmod -R a+rX "$root/var/lib/usvt-boot-test"
calib="$data/calib/$seq_name.yaml"
[ -f "$root$calib" ] || { echo "FAIL: usvt-sim wrote no $calib"; exit 1; }
mkdir -p "$root/etc/usvt"
sed -e "s|^    dataset_root: \"\" |    dataset_root: $data |" -e "s|^    sequence: \"\" |    sequence: $seq_name |" \
  -e 's|^    loop: false |    loop: true |' -e 's|^    progress_interval_s: 1.0 |    progress_interval_s: 0 |' \
  "$src/deploy/config/ingest.yaml" >"$root/etc/usvt/ingest.yaml"
sed -e "s|^    file: calib/calibration.yaml |    file: $calib |" "$src/deploy/config/sync.yaml" >"$root/etc/usvt/sync.yaml"
for edit in "dataset_root: $data" "sequence: $seq_name" "loop: true"; do
  grep -q "^    $edit " "$root/etc/usvt/ingest.yaml" || { echo "FAIL: could not set '$edit' in ingest.yaml"; exit 1; }
done
grep -q "^    file: $calib " "$root/etc/usvt/sync.yaml" || { echo "FAIL: could not set the calibration in sync.yaml"; exit 1; }

# Boot. Not registered with machined; without systemd as this machine's PID 1 there is no bus to ask for a scope
# either: the container then stays in the caller's cgroup (--keep-unit).
nspawn_args=(--quiet --directory="$root" --boot --private-network --machine="usvt-boot-$$" --register=no
  --bind-ro="$src:/usvt-test/src" --bind-ro="$build:/usvt-test/build")
[ -d /run/systemd/system ] || nspawn_args+=(--keep-unit)
say "booting systemd in systemd-nspawn (console: $work/console.log)"
t_boot=$(date +%s)
# If this script is killed (a ctest timeout), nspawn gets SIGTERM and powers the container off.
pdeath=()
! setpriv --help 2>/dev/null | grep -q -- --pdeathsig || pdeath=(setpriv --pdeathsig TERM --)
"${pdeath[@]}" systemd-nspawn "${nspawn_args[@]}" systemd.unit=usvt-boot-test.target </dev/null >"$work/console.log" 2>&1 &
nspawn_pid=$!
for i in $(seq 100); do
  leader=$(pgrep -P "$nspawn_pid" -x systemd | head -1 || true)
  [ -z "$leader" ] || break
  kill -0 "$nspawn_pid" 2>/dev/null || break
  sleep 0.2
done
no_boot() {
  echo "--- the container's console:"; tail -n 30 "$work/console.log"
  skip "systemd does not boot in systemd-nspawn on this machine ($*)"
}
[ -n "$leader" ] || no_boot "no systemd process in the container"
ct() { nsenter --target "$leader" --mount --uts --ipc --net --pid -- "$@"; }
# is-system-running: "" until systemctl reaches PID 1, then initializing/starting, then running or degraded.
state=""
for i in $(seq 180); do
  state=$(ct systemctl is-system-running 2>/dev/null || true)
  case "$state" in running | degraded) break ;; esac
  kill -0 "$nspawn_pid" 2>/dev/null || break
  sleep 0.5
done
case "$state" in
  running) ;;
  degraded) echo "note: the container's systemd is degraded: $(ct systemctl --failed --no-legend --plain | awk '{print $1}' | tr '\n' ' ')" ;;
  *) no_boot "its state stayed '$state' for 90 s" ;;
esac
say "systemd $(ct systemctl --version | head -1 | awk '{print $2}') is up in the container ($(( $(date +%s) - t_boot )) s, $state)"

failures=0
check() {  # check DESCRIPTION COMMAND...: prints ok/FAIL, counts failures
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
prop() { ct systemctl show -p "$2" --value "usvt-$1.service"; }
dump() {
  echo "--- systemctl status 'usvt-*'"
  ct systemctl status --no-pager -l --lines=15 'usvt-*' || true
  echo "--- journalctl -b -u 'usvt-*' (last 60 lines)"
  ct journalctl -b --no-pager -u 'usvt-*' | tail -n 60 || true
}
# wait_for SECONDS COMMAND...: true once COMMAND is, false after SECONDS.
wait_for() {
  local deadline=$(( $(date +%s) + $1 ))
  shift
  until "$@"; do [ "$(date +%s)" -lt "$deadline" ] || return 1; sleep 0.5; done
}
all_active() {
  local s
  for s in "${stages[@]}"; do [ "$(prop "$s" ActiveState)" = active ] || return 1; done
}
notify_with_status() { [ "$(prop "$1" Type)" = notify ] && [ -n "$(prop "$1" StatusText)" ]; }
kept_running() { [ "$(prop "$1" MainPID)" = "$2" ] && [ "$(prop "$1" NRestarts)" = 0 ]; }
restarted() {  # restarted STAGE OLD_PID: a new main process, active again
  local pid
  pid=$(prop "$1" MainPID)
  [ "$pid" != 0 ] && [ "$pid" != "$2" ] && [ "$(prop "$1" ActiveState)" = active ]
}

# 1. Install and start as on the boat.
say "deploy/install-systemd /usvt-test/build --enable (in the container)"
if ! ct /usvt-test/src/deploy/install-systemd /usvt-test/build --enable >"$work/install.log" 2>&1; then
  cat "$work/install.log"
  echo "FAIL: deploy/install-systemd"
  exit 1
fi
check "usvt.target is enabled" [ "$(ct systemctl is-enabled usvt.target)" = enabled ]
check "the edited ingest.yaml was kept, the shipped one installed beside it" \
  ct sh -c 'grep -q "loop: true" /etc/usvt/ingest.yaml && [ -f /etc/usvt/ingest.yaml.dist ]'

# 2. READY=1: a Type=notify unit is active only once its process has sent it.
t0=$(date +%s)
if wait_for 60 all_active; then
  t_active=$(date +%s)
  echo "ok: all 5 stages active (READY=1 received) $(( $(date +%s) - t0 )) s after the start"
else
  echo "FAIL: not every stage became active within 60 s"
  failures=$((failures + 1))
  t_active=$(date +%s)
fi
for s in "${stages[@]}"; do
  echo "    usvt-$s: $(prop "$s" ActiveState)/$(prop "$s" SubState), Type=$(prop "$s" Type), WatchdogUSec=$(prop "$s" WatchdogUSec), STATUS=$(prop "$s" StatusText)"
  check "usvt-$s is Type=notify with a STATUS= line" notify_with_status "$s"
done
check "usvt.target is active" [ "$(ct systemctl is-active usvt.target)" = active ]
declare -A pid_before
for s in "${stages[@]}"; do pid_before[$s]=$(prop "$s" MainPID); done

# 3. SIGKILL: Restart=on-failure, RestartSec=1.
victim=cluster
old=${pid_before[$victim]}
restarts=$(prop "$victim" NRestarts)
t0=$(date +%s)
# (never `kill 0`: that would signal this script's process group)
if [[ "$old" =~ ^[1-9][0-9]*$ ]] && ct kill -KILL "$old" && wait_for 30 restarted "$victim" "$old"; then
  echo "ok: usvt-$victim killed with SIGKILL (pid $old) is active again as pid $(prop "$victim" MainPID) after $(( $(date +%s) - t0 )) s"
else
  echo "FAIL: usvt-$victim was not restarted within 30 s of SIGKILL"
  failures=$((failures + 1))
fi
check "usvt-$victim's NRestarts went from $restarts to $((restarts + 1))" [ "$(prop "$victim" NRestarts)" = $((restarts + 1)) ]
journal_victim=$(ct journalctl -b --no-pager -o cat -u "usvt-$victim.service")
grep -E "Main process exited|Failed with result|Scheduled restart" <<<"$journal_victim" | sed 's/^/    journal: /'
check "the journal has usvt-$victim's failure result 'signal' and its restart" \
  grep -q "Scheduled restart job, restart counter is at 1" <<<"$(grep -A3 "Failed with result 'signal'" <<<"$journal_victim")"

# 4. The watchdog: a stopped process sends no WATCHDOG=1; after WatchdogSec= systemd kills it (SIGABRT, then
#    SIGKILL) and Restart=on-failure starts it again.
victim=track
old=${pid_before[$victim]}
watchdog_s=$(prop "$victim" WatchdogUSec | sed -n 's/^\([0-9]*\)s$/\1/p')
[ -n "$watchdog_s" ] || { echo "FAIL: usvt-$victim's WatchdogUSec is '$(prop "$victim" WatchdogUSec)', not whole seconds"; exit 1; }
t0=$(date +%s)
if [[ "$old" =~ ^[1-9][0-9]*$ ]] && ct kill -STOP "$old" && wait_for $((watchdog_s + 30)) restarted "$victim" "$old"; then
  t_restart=$(( $(date +%s) - t0 ))
  echo "ok: usvt-$victim stopped with SIGSTOP (pid $old) was restarted by the watchdog as pid $(prop "$victim" MainPID) after $t_restart s (WatchdogSec=${watchdog_s}s)"
  # The last WATCHDOG=1 came up to WatchdogSec=/2 before the SIGSTOP (the stages ping at half the interval).
  check "not before WatchdogSec=/2 after the stop (${t_restart} s >= $((watchdog_s / 2)) s)" \
    [ "$t_restart" -ge $((watchdog_s / 2)) ]
else
  echo "FAIL: usvt-$victim was not restarted within $((watchdog_s + 30)) s of SIGSTOP"
  failures=$((failures + 1))
fi
journal_victim=$(ct journalctl -b --no-pager -o cat -u "usvt-$victim.service")
grep -E "Watchdog timeout|Killing process|Main process exited|Failed with result|Scheduled restart" <<<"$journal_victim" |
  sed 's/^/    journal: /'
check "the journal has usvt-$victim's watchdog timeout" grep -q "Watchdog timeout" <<<"$journal_victim"
check "the journal has usvt-$victim's failure result 'watchdog'" grep -q "Failed with result 'watchdog'" <<<"$journal_victim"

# The stages left alone kept their process the whole time, longer than WatchdogSec= (their WATCHDOG=1 kept coming).
while [ $(( $(date +%s) - t_active )) -lt $((watchdog_s + 5)) ]; do sleep 1; done
for s in ingest sync detect; do
  check "usvt-$s kept running as pid ${pid_before[$s]} ($(( $(date +%s) - t_active )) s since active, NRestarts=$(prop "$s" NRestarts))" \
    kept_running "$s" "${pid_before[$s]}"
done
check "all 5 stages active at the end" all_active

# 5. The journal: systemd's lines and each stage's own (stderr reaches the journal).
journal=$(ct journalctl -b --no-pager -o cat -u 'usvt-*')
for s in "${stages[@]}"; do
  check "the journal has usvt-$s's start and its own log lines" \
    grep -q "^\[[-0-9 :.]*\] \[usvt-$s\] \[info\]" <<<"$journal"
done
check "the journal has 'Started usvt-cluster.service'" grep -q "Started usvt-cluster.service" <<<"$journal"
echo "    journal: $(wc -l <<<"$journal") lines from usvt-* since boot"

# 6. `systemctl stop usvt.target` stops every stage (PartOf=usvt.target), each cleanly on SIGTERM: inactive,
#    not failed, and well within TimeoutStopSec= (no SIGKILL).
all_inactive() {
  local s
  for s in "${stages[@]}"; do [ "$(prop "$s" ActiveState)" = inactive ] || return 1; done
}
t0=$(date +%s)
ct systemctl stop usvt.target
if wait_for 15 all_inactive; then
  echo "ok: systemctl stop usvt.target: all 5 stages inactive (not failed) after $(( $(date +%s) - t0 )) s"
else
  echo "FAIL: after systemctl stop usvt.target: $(for s in "${stages[@]}"; do printf 'usvt-%s %s ' "$s" "$(prop "$s" ActiveState)"; done)"
  failures=$((failures + 1))
fi
check "no stage needed SIGKILL to stop" [ "$(ct journalctl -b --no-pager -o cat -u 'usvt-*' | grep -c 'State .stop-sigterm. timed out')" = 0 ]

if [ "$failures" -ne 0 ]; then
  dump
  echo "FAIL: $failures checks failed"
  exit 1
fi
say "all checks passed ($(( $(date +%s) - t_boot )) s since boot)"
