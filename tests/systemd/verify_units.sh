#!/usr/bin/env bash
# Checks the systemd units of deploy/systemd offline with `systemd-analyze verify`, in a scratch root that holds
# stand-in executables and the env file, so the check needs no installation. Usage: verify_units.sh SOURCE_DIR
set -euo pipefail
src=${1:?source dir}
command -v systemd-analyze >/dev/null || { echo "systemd-analyze not installed"; exit 1; }
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root/usr/local/bin" "$root/etc/usvt" "$root/etc/systemd/system" "$root/lib/systemd/system"
for stage in ingest sync detect cluster track; do cp /bin/true "$root/usr/local/bin/usvt-$stage"; done
mkdir -p "$root/usr/bin" && cp /bin/true "$root/usr/bin/iox-roudi"  # usvt-iox-roudi.service (iceoryx package)
cp "$src"/deploy/systemd/*.service "$src"/deploy/systemd/*.target "$root/etc/systemd/system/"
cp "$src"/deploy/systemd/usvt.env "$root/etc/usvt/"
cp /lib/systemd/system/*.target "$root/lib/systemd/system/"
units=()
for f in "$root"/etc/systemd/system/*; do units+=("/etc/systemd/system/$(basename "$f")"); done
out=$(systemd-analyze verify --root="$root" "${units[@]}" 2>&1) || { echo "$out"; exit 1; }
# verify exits 0 on some warnings: treat any message about our units as a failure.
if echo "$out" | grep -q "usvt"; then echo "$out"; exit 1; fi
echo "verified ${#units[@]} units"
