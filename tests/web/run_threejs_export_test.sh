#!/usr/bin/env bash
# CTest driver of threejs_export_test.mjs: needs node and npm; installs the pinned `three`
# from package-lock.json when node_modules lacks it (npm ci --offline from the cache first).
# usage: run_threejs_export_test.sh PROBE_SH SHARED_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
for tool in node npm; do
  if ! command -v "$tool" >/dev/null; then
    echo "FAIL: $tool is missing; the three.js export test needs Node.js and npm (Debian: apt-get install nodejs npm)" >&2
    exit 1
  fi
done
if [ ! -f "$here/node_modules/three/package.json" ]; then
  echo "installing the test's npm packages (package-lock.json) into $here/node_modules"
  (cd "$here" && { npm ci --offline --no-audit --no-fund || npm ci --no-audit --no-fund; }) >&2
fi
exec node "$here/threejs_export_test.mjs" "$@"
