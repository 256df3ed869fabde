#!/usr/bin/env bash
# CTest driver of bench/peers's checks (tests/peers/CMakeLists.txt):
#   run_test.sh mapping|smoke PEERS_BENCH PROBE_SH
# Needs node, npm and chromium; installs the pinned npm packages when node_modules lacks them.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
what=$1 peers_bench=$2 probe_sh=$3
for tool in node npm "${CHROMIUM:-/usr/bin/chromium}"; do
  if ! command -v "$tool" >/dev/null; then
    echo "FAIL: $tool is missing; bench/peers's checks need Node.js, npm and Chromium (Debian: apt-get install nodejs npm chromium)" >&2
    exit 1
  fi
done
"$here/install_packages.sh"
case $what in
  mapping)
    PEERS_BENCH=$peers_bench exec node --test "$here/mapping_test.mjs" ;;
  smoke)
    build=$(cd "$(dirname "$peers_bench")/.." && pwd)
    [ "$(cd "$(dirname "$probe_sh")" && pwd)" = "$build/bin" ] || { echo "FAIL: probe-sh and peers-bench must share a build folder" >&2; exit 1; }
    out=$(mktemp -d)
    trap 'rm -rf "$out"' EXIT
    node "$here/peers.mjs" --smoke --build "$build" --out "$out"
    for f in peers.md peers_error_time.svg; do
      [ -s "$out/$f" ] || { echo "FAIL: $f was not written" >&2; exit 1; }
    done
    for tool in three.js Babylon.js "seed's trig loop" "ours: probe-sh" "ours: library call"; do
      grep -q "| $tool |" "$out/peers.md" || { echo "FAIL: peers.md has no row of $tool" >&2; exit 1; }
    done
    if grep -q "| NaN \|| - |" "$out/peers.md"; then echo "FAIL: peers.md has a missing number" >&2; exit 1; fi
    # Babylon.js as a new process computes what its call in this process does, on every probe.
    node -e '
      const rows = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8")).rows;
      const cases = [...new Set(rows.map((r) => `${r.probe} ${r.size}`))];
      for (const c of cases) {
        const of = (v) => rows.find((r) => `${r.probe} ${r.size}` === c && r.tool === "babylon" && r.variant.startsWith(v));
        const call = of("default"), proc = of("new process");
        if (!call || !proc) throw new Error(`${c}: no Babylon.js row ${call ? "as a process" : "called in process"}`);
        if (JSON.stringify(call.L) !== JSON.stringify(proc.L)) throw new Error(`${c}: Babylon.js as a process gave other coefficients`);
      }' "$out/peers.json"
    echo "smoke: peers.md and peers_error_time.svg written with every tool" ;;
  *) echo "usage: run_test.sh mapping|smoke PEERS_BENCH PROBE_SH" >&2; exit 2 ;;
esac
