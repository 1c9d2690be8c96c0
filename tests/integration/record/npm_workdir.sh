# Sourced by the interop tests in this folder (POSIX sh): npm_workdir JS_SRC_DIR WORK_DIR copies the JavaScript
# checks into WORK_DIR and installs their locked packages there, or exits 77 (ctest SKIP_RETURN_CODE) with the
# reason when node or npm is missing or the packages cannot be installed.
npm_workdir() {
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    echo "SKIP: node/npm not installed; the MCAP interop check needs them" >&2
    exit 77
  fi
  mkdir -p "$2"
  cp "$1/package.json" "$1/package-lock.json" "$1"/*.mjs "$2/"
  if [ ! -d "$2/node_modules/@mcap/core" ]; then
    if ! (cd "$2" && npm ci --no-audit --no-fund --loglevel=error); then
      echo "SKIP: npm ci failed (registry unreachable?); interop not checked" >&2
      exit 77
    fi
  fi
}
