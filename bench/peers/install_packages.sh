#!/usr/bin/env bash
# Installs bench/peers's pinned npm packages (package-lock.json) into bench/peers/node_modules
# when one is missing: npm ci from the local cache first, then from the registry.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
for pkg in three @babylonjs/core playwright-core; do
  if [ ! -f "$here/node_modules/$pkg/package.json" ]; then
    echo "bench/peers: installing the pinned npm packages (package-lock.json) into $here/node_modules" >&2
    (cd "$here" && { npm ci --offline --no-audit --no-fund || npm ci --no-audit --no-fund; }) >&2
    break
  fi
done
