#!/usr/bin/env bash
# CTest driver of the Node.js tests that need the npm packages (threejs_export_test.mjs,
# babylon_gltf_export_test.mjs, threejs_embedding_test.mjs): needs node and npm; installs the
# pinned packages of package-lock.json when node_modules lacks one of them (npm ci --offline
# from the cache first), then runs the test with the remaining arguments.
# usage: run_export_test.sh TEST.mjs ARGS...   (the export tests: PROBE_SH SHARED_DIR;
#        the embedding test: PROBE_SERVER)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
script=$1; shift
for tool in node npm; do
  if ! command -v "$tool" >/dev/null; then
    echo "FAIL: $tool is missing; the export tests need Node.js and npm (Debian: apt-get install nodejs npm)" >&2
    exit 1
  fi
done
missing=$(cd "$here" && node -e '
  const deps = Object.keys(require("./package.json").dependencies);
  const fs = require("fs");
  console.log(deps.filter((d) => !fs.existsSync(`node_modules/${d}/package.json`)).join(" "));')
if [ -n "$missing" ]; then
  echo "installing the tests' npm packages (package-lock.json; missing: $missing) into $here/node_modules"
  (cd "$here" && { npm ci --offline --no-audit --no-fund || npm ci --no-audit --no-fund; }) >&2
fi
exec node "$here/$script" "$@"
