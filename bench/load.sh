#!/usr/bin/env bash
# Load figures by hand (not a test): wrk against probe-server with the Redis cache, directly
# against one replica and through nginx in front of two, with a few connections and with 10x
# more connections than the replicas' HTTP worker threads.
#   bench/load.sh [SECONDS=60] [CONNECTIONS=4] [PROBE=../shared/probes/polyhaven/lebombo_1k.hdr]
# Needs wrk, redis-server, nginx (apt-get install wrk redis-server nginx) and a build
# (BUILD_DIR, default build). Replicas: --threads 8 --queue 4 --compute-threads 2 (LOAD_THREADS,
# LOAD_QUEUE), Redis with maxmemory 2 GiB, allkeys-lru (uncached uploads are 1.4 MB each).
# Prints, per case: requests/s, p50, p99, answers by status (2xx, 429, other), socket errors,
# and each replica's peak RSS (VmHWM, reset before every case) and Redis's peak memory.
#   GET  cached:   GET /v1/probes/{id} of the stored probe (a memory hit).
#   POST uncached: every request the probe's bytes with a new comment line in its Radiance
#                  header (a counter), so each one decodes and projects 1024x512 texels.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}; conns=${2:-4}; probe=${3:-../shared/probes/polyhaven/lebombo_1k.hdr}
workers=${LOAD_THREADS:-8}; queue=${LOAD_QUEUE:-4}; many=$((10 * workers))
bin=${BUILD_DIR:-build}/bin/probe-server
[[ -f $probe ]] || { echo "load.sh: no probe at $probe (../shared is absent: pass a Radiance .hdr)"; exit 2; }
head -c 11 "$probe" | grep -q '^#?RADIANCE' || { echo "load.sh: $probe is not a Radiance .hdr"; exit 2; }
for p in wrk redis-server; do command -v $p >/dev/null || { echo "load.sh: $p not installed"; exit 2; }; done
nginx=$(command -v nginx || echo /usr/sbin/nginx)
[[ -x $nginx ]] || { echo "load.sh: nginx not installed"; exit 2; }
[[ -x $bin ]] || { echo "load.sh: build first ($bin missing)"; exit 2; }
dir=$(mktemp -d /tmp/probe-load-XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true
  [[ -n ${LOAD_KEEP:-} ]] || rm -rf "$dir"; }  # LOAD_KEEP=1 keeps the logs
trap cleanup EXIT
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
wait_http() { for _ in $(seq 200); do curl -fs "http://127.0.0.1:$1/healthz" >/dev/null && return 0; sleep 0.05; done; return 1; }

rport=$(free_port)
redis-server --bind 127.0.0.1 --port "$rport" --save '' --appendonly no --dir "$dir" \
  --maxmemory 2gb --maxmemory-policy allkeys-lru --daemonize no >"$dir/redis.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do redis-cli -p "$rport" ping 2>/dev/null | grep -q PONG && break; sleep 0.05; done
replica() {  # name port
  "$bin" --host 127.0.0.1 --port "$2" --cache-dir "$dir/$1" --cache "redis://127.0.0.1:$rport" \
    --renderer none --threads "$workers" --queue "$queue" --compute-threads 2 --access-log off \
    2>"$dir/$1.log" &
  pids+=($!)
  eval "pid_$1=$!"
  wait_http "$2"
}
pa=$(free_port); replica a "$pa"
pb=$(free_port); replica b "$pb"
pn=$(free_port)
mkdir -p "$dir/nginx"
user=""; [[ $(id -u) == 0 ]] && user="user root;"
cat >"$dir/nginx/nginx.conf" <<CONF
$user
worker_processes 2;
pid $dir/nginx/nginx.pid;
error_log $dir/nginx/error.log warn;
events { worker_connections 1024; }
http {
  access_log off;
  client_body_temp_path $dir/nginx/body; proxy_temp_path $dir/nginx/proxy;
  fastcgi_temp_path $dir/nginx/fcgi; uwsgi_temp_path $dir/nginx/uwsgi; scgi_temp_path $dir/nginx/scgi;
  client_max_body_size 64m;
  client_body_buffer_size 2m;  # bodies in memory: one write to the replica, no 40 ms stalls
  # Idle upstream connections closed by nginx before the replicas' own 5 s keep-alive ends.
  upstream probe { server 127.0.0.1:$pa; server 127.0.0.1:$pb; keepalive 32; keepalive_timeout 4s; }
  server {
    listen 127.0.0.1:$pn;
    location / { proxy_pass http://probe; proxy_http_version 1.1; proxy_set_header Connection ""; }
  }
}
CONF
"$nginx" -p "$dir/nginx" -c "$dir/nginx/nginx.conf" -e "$dir/nginx/error.log" -g 'daemon off;' &
pids+=($!)
wait_http "$pn"

# Counts answers by status in every wrk thread; done() prints them (wrk's own report has only
# "Non-2xx or 3xx responses").
cat >"$dir/count.lua" <<'LUA'
threads = {}
ok, busy, other = 0, 0, 0  -- globals: done() reads them per thread
function setup(thread) table.insert(threads, thread) end
function response(status, headers, body)
  if status >= 200 and status < 300 then ok = ok + 1
  elseif status == 429 then busy = busy + 1
  else other = other + 1 end
end
function done(summary, latency, requests)
  local a, b, c = 0, 0, 0
  for _, t in ipairs(threads) do a = a + t:get("ok"); b = b + t:get("busy"); c = c + t:get("other") end
  io.write(string.format("STATUS %d %d %d\n", a, b, c))
end
LUA
{ cat "$dir/count.lua"; printf 'wrk.path = "/v1/probes/%s"\n' "$(sha256sum "$probe" | cut -c1-64)"; } >"$dir/get.lua"
{ cat "$dir/count.lua"; cat <<LUA; } >"$dir/post.lua"
local f = assert(io.open("$(realpath "$probe")", "rb"))
local bytes = f:read("*a"); f:close()
local rest = bytes:sub(12)  -- after "#?RADIANCE\\n"
local n, tid = 0, ""
local base_setup = setup
function setup(thread)
  base_setup(thread)
  thread:set("tid", tostring(#threads) .. "-" .. tostring(os.time()))
end
function request()
  n = n + 1
  local body = "#?RADIANCE\\n# load " .. tid .. "-" .. n .. "\\n" .. rest
  return wrk.format("POST", "/v1/probes", {["Content-Type"] = "application/octet-stream"}, body)
end
LUA
# The stored probe for the cached GETs, in both replicas' memory (again before each GET case:
# the uncached uploads push it out of the memory LRUs and out of Redis's maxmemory).
seed() {
  local id; id=$(curl -fs -X POST -H 'Content-Type: application/octet-stream' --data-binary @"$probe" \
    "http://127.0.0.1:$pa/v1/probes" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
  curl -fs "http://127.0.0.1:$pb/v1/probes/$id" >/dev/null
}
seed

hwm() { awk '/VmHWM/ {printf "%.0f", $2 / 1024}' "/proc/$1/status"; }
run() {  # label port connections script
  local label=$1 port=$2 c=$3 script=$4
  [[ $script == *get.lua ]] && seed
  for pid in "$pid_a" "$pid_b"; do echo 5 >"/proc/$pid/clear_refs"; done  # resets VmHWM
  redis-cli -p "$rport" memory purge >/dev/null
  local out; out=$(wrk -t2 -c"$c" -d"${secs}s" --timeout 30s --latency -s "$script" "http://127.0.0.1:$port" 2>&1)
  printf "== %s, %s connections\n%s\n" "$label" "$c" "$out" >>"${LOAD_LOG:-/dev/null}"
  local rps p50 p99 st sock
  rps=$(awk '/Requests\/sec/ {print $2}' <<<"$out")
  p50=$(awk '$1=="50%" {print $2}' <<<"$out")
  p99=$(awk '$1=="99%" {print $2}' <<<"$out")
  st=$(awk '/^STATUS/ {print $2, $3, $4}' <<<"$out")
  sock=$(awk '/Socket errors/ {gsub(",",""); print $4+$6+$8+$10}' <<<"$out"); sock=${sock:-0}
  printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s |\n' "$label" "$c" "$rps" "$p50" "$p99" \
    $st "$sock" "$(hwm "$pid_a")" "$(hwm "$pid_b")"
}
echo "wrk -t2 -d${secs}s on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs));"
echo "replicas --threads $workers --queue $queue --compute-threads 2 --cache redis://; probe $(basename "$probe") ($(stat -c %s "$probe") bytes)"
echo
echo "| case | connections | requests/s | p50 | p99 | 2xx | 429 | other | socket errors | peak RSS a / b (MiB) |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for c in "$conns" "$many"; do
  run "GET cached, one replica"        "$pa" "$c" "$dir/get.lua"
  run "GET cached, nginx + 2 replicas" "$pn" "$c" "$dir/get.lua"
  run "POST uncached, one replica"     "$pa" "$c" "$dir/post.lua"
  run "POST uncached, nginx + 2"       "$pn" "$c" "$dir/post.lua"
done
echo
echo "redis: peak $(redis-cli -p "$rport" info memory | awk -F: '/^used_memory_peak_human/ {print $2}' | tr -d '\r'), evicted $(redis-cli -p "$rport" info stats | awk -F: '/^evicted_keys/ {print $2}' | tr -d '\r') keys"
