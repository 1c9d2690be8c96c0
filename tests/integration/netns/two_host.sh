#!/usr/bin/env bash
# Boat and shore as two hosts: two network namespaces joined by a veth pair, unicast discovery with multicast
# off (deploy/cyclonedds/twohost-lossy.xml), packet loss injected by Cyclone (Internal/Test/XmitLossiness, per
# mille of the packets every process sends). The boat runs ingest, sync, detect (file backend), cluster and
# track in real time on a simulated sequence; the shore runs usvt-record, usvt-spy echo of the tracks and
# usvt-spy health. Checks: the shore sees the pipeline's topics and the stages' per-topic counters, every
# reliable TrackList arrives with exactly the tracker's own rows, best-effort images arrive in part at least.
# Prints per topic what was published on the boat and what the shore received.
# Usage: two_host.sh BUILD_DIR SOURCE_DIR DOMAIN_ID LOSS_PERMILLE
# Exit 77 (skipped) when network namespaces cannot be created or entered (not root, no CAP_NET_ADMIN, / not a
# mount point as in a chroot).
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; loss=${4:?loss per mille}
readonly prefix=usvtnet
boat_ns=$prefix-$$-boat
shore_ns=$prefix-$$-shore
boat_if=unb$$
shore_if=uns$$
boat_ip=10.250.$((domain % 256)).1
shore_ip=10.250.$((domain % 256)).2
frames=150
step_timeout=90  # no single process may outlive this [s]; ctest's TIMEOUT is above the sum of the waits
work=$(mktemp -d)
pids=()
ok=0

cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  for ns in "$boat_ns" "$shore_ns"; do
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null || true; done
    ip netns del "$ns" 2>/dev/null || true
  done
  if [ $ok -eq 0 ]; then
    for log in "$work"/*.log; do
      [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 25 "$log"; }
    done
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Namespaces left by a run of this script that was killed (e.g. by a ctest timeout): their creator is gone.
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep "^$prefix-" || true); do
  creator=${ns#"$prefix"-}; creator=${creator%%-*}
  kill -0 "$creator" 2>/dev/null || ip netns del "$ns" 2>/dev/null || true
done

# netns_unusable: prints why network namespaces cannot be used here, nothing when they can. Creating one needs root
# or CAP_NET_ADMIN; running in one (`ip netns exec`) remounts / as a slave, which fails where / is not a mount
# point (a chroot, many containers). Both are tried on a scratch namespace.
netns_unusable() {
  local probe=$prefix-$$-probe err
  command -v ip >/dev/null || { echo "no \`ip\` command (package iproute2)"; return; }
  if ! err=$(ip netns add "$probe" 2>&1); then
    echo "cannot create a network namespace ($err): needs root or CAP_NET_ADMIN"
    return
  fi
  if ! err=$(ip netns exec "$probe" true 2>&1); then
    echo "cannot run in a network namespace ($err): \`ip netns exec\` needs / to be a mount point (not in a chroot)"
  fi
  ip netns del "$probe" 2>/dev/null || true
}
reason=$(netns_unusable)
if [ -n "$reason" ]; then
  echo "SKIP: $reason"
  exit 77
fi
ip netns add "$boat_ns"
ip netns add "$shore_ns"
ip link add "$boat_if" type veth peer name "$shore_if"
ip link set "$boat_if" netns "$boat_ns"
ip link set "$shore_if" netns "$shore_ns"
ip -n "$boat_ns" addr add "$boat_ip/24" dev "$boat_if"
ip -n "$shore_ns" addr add "$shore_ip/24" dev "$shore_if"
for ns in "$boat_ns" "$shore_ns"; do ip -n "$ns" link set lo up; done
ip -n "$boat_ns" link set "$boat_if" up
ip -n "$shore_ns" link set "$shore_if" up

"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 640 --height 360 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
config="$src/deploy/config"
dds="$src/deploy/cyclonedds/twohost-lossy.xml"
common=(--dds-config "$dds" --domain "$domain")

# on_host NS PEER LOG COMMAND...: runs COMMAND in the background in namespace NS, bounded by step_timeout.
on_host() {
  local ns=$1 peer=$2 log=$3
  shift 3
  ip netns exec "$ns" env USVT_PEER_ADDRESS="$peer" USVT_XMIT_LOSS_PERMILLE="$loss" \
    timeout --foreground "$step_timeout" "$@" >"$log" 2>&1 &
  pids+=($!)
}
boat() { on_host "$boat_ns" "$shore_ip" "$@"; }
shore() { on_host "$shore_ns" "$boat_ip" "$@"; }
fail() {
  echo "FAIL ($loss per mille): $*"
  exit 1
}
# wait_until SECONDS COMMAND...: polls COMMAND every 0.2 s until it succeeds; fails after SECONDS.
wait_until() {
  local deadline=$((SECONDS + $1))
  shift
  until "$@"; do
    [ $SECONDS -lt $deadline ] || return 1
    sleep 0.2  # poll period
  done
}

# Shore first, so its readers exist when the boat starts publishing.
spy="$build/services/tools/spy/usvt-spy"
shore "$work/record.log" "$build/services/tools/record/usvt-record" --all --counted --out "$work/shore.mcap" "${common[@]}"
record_pid=${pids[-1]}
shore "$work/tracks.jsonl" "$spy" "${common[@]}" --timeout-ms 60000 echo usvt/track/tracks --full
echo_pid=${pids[-1]}
shore "$work/health.txt" "$spy" "${common[@]}" --timeout-ms 60000 health --period-s 1
health_pid=${pids[-1]}

boat "$work/sync.log" "$build/services/sync/usvt-sync" --config "$config/sync.yaml" --dataset "$work/data" \
  "${common[@]}" --log-level info
sync_pid=${pids[-1]}
boat "$work/detect.log" "$build/services/detect/usvt-detect" --config "$config/detect.yaml" \
  --dataset "$work/data" --backend file "${common[@]}" --log-level info
detect_pid=${pids[-1]}
boat "$work/cluster.log" "$build/services/cluster/usvt-cluster" --config "$config/cluster.yaml" "${common[@]}" \
  --log-level info
cluster_pid=${pids[-1]}
boat "$work/track.log" "$build/services/track/usvt-track" --config "$config/track.yaml" \
  --out "$work/tracks.txt" --exit-after-sequence "${common[@]}" --log-level info
track_pid=${pids[-1]}

declare -A stage_pid=([sync]=$sync_pid [detect]=$detect_pid [cluster]=$cluster_pid [track]=$track_pid)
# The replay starts once the shore's echo and recorder read the tracks (seen from the boat) and ingest's own
# readers (sync, detect and the shore's recorder; sync, track and the recorder for the end of sequence) matched.
stages_alive() {
  local name pid
  for name in sync detect cluster track; do
    pid=${stage_pid[$name]}
    kill -0 "$pid" 2>/dev/null || { wait "$pid" || true; fail "usvt-$name exited early (see $name.log)"; }
  done
}
tracks_readers() {
  stages_alive
  ip netns exec "$boat_ns" env USVT_PEER_ADDRESS="$shore_ip" USVT_XMIT_LOSS_PERMILLE="$loss" \
    timeout 20 "$spy" "${common[@]}" ls --wait-ms 1000 >"$work/ls.txt" 2>/dev/null || return 1
  awk '$1 == "usvt/track/tracks" && $4 >= 2 { found = 1 } END { exit !found }' "$work/ls.txt"
}
wait_until 40 tracks_readers || fail "the shore's track readers were not discovered from the boat"
boat "$work/ingest.log" "$build/services/ingest/usvt-ingest" --config "$config/ingest.yaml" \
  --dataset "$work/data" --seq "$seq_name" "${common[@]}" --log-level info --quiet --camera-readers 3 \
  --radar-readers 2 --nav-readers 2 --eos-readers 3 --wait-timeout 30
ingest_pid=${pids[-1]}
wait "$ingest_pid" || fail "usvt-ingest failed"
wait "$track_pid" || fail "usvt-track did not finish the sequence"

tracklists=$(sed -n 's/.*end of sequence after \([0-9]*\) frames.*/\1/p' "$work/track.log" | tail -1)
[ -n "$tracklists" ] || fail "usvt-track did not report the end of the sequence"
echo_count() { [ "$(grep -c '^{' "$work/tracks.jsonl" || true)" -ge "$tracklists" ]; }
wait_until 30 echo_count || echo "note: the shore's echo has $(grep -c '^{' "$work/tracks.jsonl") of $tracklists"
for pid in $sync_pid $detect_pid $cluster_pid; do kill -TERM "$pid" 2>/dev/null || true; done
for pid in $sync_pid $detect_pid $cluster_pid; do wait "$pid" || fail "a boat stage did not stop cleanly"; done
# The stopped stages' last health samples reach the shore's table.
last_stage_table() {
  awk '/^STAGE +HOST +PID +STATE/ { delete rows; n = 0; on = 1; next } /^$/ { on = 0 } on { rows[n++] = $0 }
       END { for (i = 0; i < n; i++) print rows[i] }' "$work/health.txt"
}
final_health() {
  last_stage_table | awk '$4 == "STAGE_STOPPING" { stopped[$1] = 1 }
                          END { exit !(stopped["sync"] && stopped["detect"] && stopped["cluster"]) }'
}
wait_until 10 final_health || true
for pid in $echo_pid $health_pid $record_pid; do kill -TERM "$pid" 2>/dev/null || true; done
for pid in $echo_pid $health_pid $record_pid; do wait "$pid" || true; done
pids=()

"$build/services/tools/record/usvt-record" info "$work/shore.mcap" >"$work/info.txt" 2>&1 ||
  fail "usvt-record info: $(cat "$work/info.txt")"
recorded() { awk -v t="$1" '$1 == t { n = $3 } END { print n + 0 }' "$work/info.txt"; }
stopped_after() { sed -n 's/.*stopping after \([0-9]*\) frames.*/\1/p' "$work/$1.log" | tail -1; }
published_line=$(grep "published .* camera frames" "$work/ingest.log" | tail -1)
published() { echo "$published_line" | sed -n "s/.* \([0-9]*\) $1.*/\1/p"; }

# 1. The shore sees the pipeline's topics.
for topic in usvt/camera/image usvt/radar/scan usvt/sync/frame usvt/detect/detections usvt/cluster/clusters \
  usvt/track/tracks usvt/health; do
  [ "$(recorded $topic)" -gt 0 ] || fail "the shore recorded nothing on $topic"
done
# 2. Reliable tracks all arrive: every TrackList, with exactly the rows of the tracker's own file.
[ "$(recorded usvt/track/tracks)" -eq "$tracklists" ] ||
  fail "the shore recorded $(recorded usvt/track/tracks) TrackLists of the $tracklists the tracker published"
awk '{ if (!match($0, /"frame":[0-9]+/)) next; frame = substr($0, RSTART + 8, RLENGTH - 8)
       rest = $0; while (match(rest, /"id":[0-9]+/)) { print frame "," substr(rest, RSTART + 5, RLENGTH - 5)
                                                       rest = substr(rest, RSTART + RLENGTH) } }' \
  "$work/tracks.jsonl" | sort >"$work/shore_rows.txt"
cut -d, -f1,2 "$work/tracks.txt" | sort >"$work/tracker_rows.txt"
[ -s "$work/tracker_rows.txt" ] || fail "the tracker wrote no rows"
cmp -s "$work/shore_rows.txt" "$work/tracker_rows.txt" ||
  fail "the shore's TrackLists hold $(wc -l <"$work/shore_rows.txt") (frame, id) rows, the tracker's file" \
    "$(wc -l <"$work/tracker_rows.txt")"
# 3. The stages' per-topic counters reach the shore's health table (last table printed).
awk '/^STAGE +HOST +PID +TOPIC/ { delete rows; n = 0; on = 1; next } /^$/ { on = 0 } on { rows[n++] = $0 }
     END { for (i = 0; i < n; i++) print rows[i] }' "$work/health.txt" >"$work/topics.txt"
for pair in sync:usvt/camera/image sync:usvt/radar/scan detect:usvt/camera/image cluster:usvt/sync/frame \
  track:usvt/detect/detections track:usvt/cluster/clusters; do
  awk -v s="${pair%%:*}" -v t="${pair#*:}" '$1 == s && $4 == t && $5 > 0 { found = 1 } END { exit !found }' \
    "$work/topics.txt" || fail "no received count of ${pair#*:} in ${pair%%:*}'s health at the shore"
done
# 4. Best-effort images degrade gracefully: some arrive, the rest is lost without stalling anything.
[ "$(recorded usvt/camera/image)" -gt 0 ] || fail "no camera image reached the shore"

echo "two hosts, XmitLossiness $loss per mille: published on the boat -> recorded on the shore"
report() {  # topic, published count
  local got
  got=$(recorded "$1")
  awk -v t="$1" -v sent="$2" -v got="$got" \
    'BEGIN { printf "  %-26s %5d -> %5d  (%.1f %% lost)\n", t, sent, got, (sent > 0 ? 100 * (sent - got) / sent : 0) }'
}
report usvt/camera/image "$(published "camera frames")"
report usvt/radar/scan "$(published "radar scans")"
report usvt/gps/fix "$(published "GPS fixes")"
report usvt/imu/sample "$(published "IMU samples")"
report usvt/sync/frame "$(stopped_after sync)"
report usvt/detect/detections "$(stopped_after detect)"
report usvt/cluster/clusters "$(stopped_after cluster)"
report usvt/track/tracks "$tracklists"
echo "stage inputs on the boat (usvt-spy health at the shore, last table):"
grep -m1 "^STAGE .*TOPIC" "$work/health.txt" | sed 's/^/  /'
sed 's/^/  /' "$work/topics.txt"
ok=1
