#!/usr/bin/env bash
# The cached re-POST (a benchmark, not a test): the same 1k Poly Haven probe (about 1.4 MB)
# POSTed again to a server that already holds it, timed by curl on loopback (time_total), and
# in the same run the floor of the transport: the same bytes POSTed to /healthz, which the
# server receives whole and answers 405 without any service work. Medians of RUNS requests
# each, curl's default `Expect: 100-continue` and without it.
#   bench/repost.sh [RUNS=51] [PROBE=../shared/probes/polyhaven/adams_place_bridge_1k.hdr]
# BUILD_DIR (default build) names the server; BASELINE_BIN=path adds the same rows for another
# probe-server binary (e.g. one built from an older commit).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-51}; probe=${2:-../shared/probes/polyhaven/adams_place_bridge_1k.hdr}
bin=${BUILD_DIR:-build}/bin/probe-server
[[ -f $probe ]] || { echo "repost.sh: no probe at $probe (../shared is absent: pass a file)"; exit 2; }
[[ -x $bin ]] || { echo "repost.sh: build first ($bin missing)"; exit 2; }
command -v curl >/dev/null || { echo "repost.sh: curl not installed"; exit 2; }
dir=$(mktemp -d /tmp/probe-repost-XXXXXX); pid=''
cleanup() { [[ -n $pid ]] && kill "$pid" 2>/dev/null; wait 2>/dev/null || true; rm -rf "$dir"; }
trap cleanup EXIT
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

# median p10 p90 of the seconds on stdin, in ms
stats() { sort -g | awk '{v[NR]=$1} END {printf "%.2f | %.2f | %.2f", 1000*v[int((NR+1)/2)], 1000*v[int(NR*0.1)+1], 1000*v[int(NR*0.9)]}'; }
timed() {  # url expect-header -> one line per request: seconds
  for _ in $(seq "$runs"); do
    curl -s -o /dev/null -w '%{time_total}\n' -H 'Content-Type: application/octet-stream' \
      ${2:+-H "$2"} --data-binary @"$probe" "$1"
  done
}
rows() {  # binary label
  local port; port=$(free_port)
  "$1" --host 127.0.0.1 --port "$port" --cache-dir "$dir/cache-$2" --renderer none --access-log off \
    >"$dir/$2.log" 2>&1 &
  pid=$!
  for _ in $(seq 200); do curl -fs "http://127.0.0.1:$port/healthz" >/dev/null && break; sleep 0.05; done
  local b=http://127.0.0.1:$port
  code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Content-Type: application/octet-stream' --data-binary @"$probe" "$b/v1/probes")
  [[ $code == 201 || $code == 200 ]] || { echo "repost.sh: the first upload answered $code"; exit 1; }
  code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Content-Type: application/octet-stream' --data-binary @"$probe" "$b/v1/probes")
  [[ $code == 200 ]] || { echo "repost.sh: the re-POST answered $code, not 200"; exit 1; }
  for expect in '' 'Expect:'; do
    local how=${expect:+, no Expect}; how=${how:-, Expect: 100-continue}
    echo "| $2: cached re-POST$how | $(timed "$b/v1/probes" "$expect" | stats) |"
    echo "| $2: the same bytes to /healthz (405, floor)$how | $(timed "$b/healthz" "$expect" | stats) |"
  done
  kill "$pid"; wait "$pid" 2>/dev/null || true; pid=''
}

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "probe: $probe ($(stat -c %s "$probe") bytes), $runs requests per row, curl $(curl --version | head -1 | cut -d' ' -f2)"
echo
echo "| case | median ms | p10 ms | p90 ms |"
echo "|---|---:|---:|---:|"
rows "$bin" this
[[ -n ${BASELINE_BIN:-} ]] && rows "$BASELINE_BIN" baseline
exit 0
