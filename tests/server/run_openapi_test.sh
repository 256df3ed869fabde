#!/usr/bin/env bash
# CTest driver of openapi_test.mjs: needs node and npm; installs the pinned npm packages of
# tests/web (package-lock.json, ajv among them) when node_modules lacks ajv.
# usage: run_openapi_test.sh PROBE_SERVER
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
web="$here/../web"
for tool in node npm; do
  if ! command -v "$tool" >/dev/null; then
    echo "FAIL: $tool is missing; the OpenAPI test needs Node.js and npm (Debian: apt-get install nodejs npm)" >&2
    exit 1
  fi
done
if [ ! -f "$web/node_modules/ajv/package.json" ]; then
  echo "installing the test's npm packages (tests/web/package-lock.json) into $web/node_modules"
  (cd "$web" && { npm ci --offline --no-audit --no-fund || npm ci --no-audit --no-fund; }) >&2
fi
exec node "$here/openapi_test.mjs" "$@"
