#!/usr/bin/env bash
# Load figures by hand (not a test): wrk against probe-server with the Redis cache, directly
# against one replica and through nginx in front of two.
#   bench/load.sh [SECONDS=10] [CONNECTIONS=32] [THREADS=2]
# Needs wrk, redis-server, nginx (apt-get install wrk redis-server nginx) and a build
# (BUILD_DIR, default build). Prints, per case: requests/s, p50, p99, errors, and the peak RSS
# (VmHWM) of each replica afterwards. Everything runs on loopback ports in a temp folder.
#   GET  cached:   GET /v1/probes/{id} of one stored probe (a memory hit).
#   POST uncached: every request a new 64x32 PFM (a counter in its header), so each computes.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-10}; conns=${2:-32}; threads=${3:-2}
bin=${BUILD_DIR:-build}/bin/probe-server
for p in wrk redis-server; do command -v $p >/dev/null || { echo "load.sh: $p not installed"; exit 2; }; done
nginx=$(command -v nginx || echo /usr/sbin/nginx)
[[ -x $nginx ]] || { echo "load.sh: nginx not installed"; exit 2; }
[[ -x $bin ]] || { echo "load.sh: build first ($bin missing)"; exit 2; }
dir=$(mktemp -d /tmp/probe-load-XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$dir"; }
trap cleanup EXIT
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
wait_http() { for _ in $(seq 200); do curl -fs "http://127.0.0.1:$1/healthz" >/dev/null && return 0; sleep 0.05; done; return 1; }

rport=$(free_port)
redis-server --bind 127.0.0.1 --port "$rport" --save '' --appendonly no --dir "$dir" --daemonize no >"$dir/redis.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do redis-cli -p "$rport" ping 2>/dev/null | grep -q PONG && break; sleep 0.05; done
replica() {  # name port
  "$bin" --host 127.0.0.1 --port "$2" --cache-dir "$dir/$1" --cache "redis://127.0.0.1:$rport" \
    --renderer none --queue 256 2>"$dir/$1.log" &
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
  client_body_buffer_size 1m;  # bodies in memory: one write to the replica, no 40 ms stalls
  upstream probe { server 127.0.0.1:$pa; server 127.0.0.1:$pb; keepalive 64; }
  server {
    listen 127.0.0.1:$pn;
    location / { proxy_pass http://probe; proxy_http_version 1.1; proxy_set_header Connection ""; }
  }
}
CONF
"$nginx" -p "$dir/nginx" -c "$dir/nginx/nginx.conf" -e "$dir/nginx/error.log" -g 'daemon off;' &
pids+=($!)
wait_http "$pn"

# One stored probe for the cached GETs.
cat >"$dir/post.lua" <<'LUA'
local n = 0
local pixels = string.rep("\0\0\128\63", 64 * 32 * 3)  -- float 1.0, little-endian
local threads = 0
function setup(thread)  -- each wrk thread its own prefix: every body unique
  threads = threads + 1
  thread:set("tid", tostring(threads) .. "0" .. tostring(os.time()))
end
function request()
  n = n + 1
  local body = "PF\n64 32\n-1." .. tid .. n .. "\n" .. pixels
  return wrk.format("POST", "/v1/probes", {["Content-Type"] = "application/octet-stream"}, body)
end
LUA
seed=$(python3 -c 'import sys; sys.stdout.buffer.write(b"PF\n64 32\n-1.0\n" + b"\0\0\x80\x3f" * (64*32*3))' > "$dir/seed.pfm"; \
  curl -fs -X POST -H 'Content-Type: application/octet-stream' --data-binary @"$dir/seed.pfm" "http://127.0.0.1:$pa/v1/probes" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
curl -fs "http://127.0.0.1:$pb/v1/probes/$seed" >/dev/null  # into b's memory too

run() {  # label port args...
  local label=$1 port=$2; shift 2
  local out; out=$(wrk -t"$threads" -c"$conns" -d"${secs}s" --latency "$@" "http://127.0.0.1:$port" 2>&1)
  local rps p50 p99 non2xx sock
  rps=$(awk '/Requests\/sec/ {print $2}' <<<"$out")
  p50=$(awk '$1=="50%" {print $2}' <<<"$out")
  p99=$(awk '$1=="99%" {print $2}' <<<"$out")
  non2xx=$(awk '/Non-2xx/ {print $NF}' <<<"$out"); non2xx=${non2xx:-0}
  sock=$(awk '/Socket errors/ {gsub(",",""); print $4+$6+$8+$10}' <<<"$out"); sock=${sock:-0}
  printf '%-34s %10s req/s  p50 %8s  p99 %8s  errors %s (non-2xx %s, socket %s)\n' \
    "$label" "$rps" "$p50" "$p99" "$((non2xx + sock))" "$non2xx" "$sock"
}
echo "wrk -t$threads -c$conns -d${secs}s on $(nproc) cores; probe-server with --cache redis://"
get_lua="$dir/get.lua"; printf 'wrk.path = "/v1/probes/%s"\n' "$seed" >"$get_lua"
run "GET cached, one replica"        "$pa" -s "$get_lua"
run "GET cached, nginx + 2 replicas" "$pn" -s "$get_lua"
run "POST uncached, one replica"     "$pa" -s "$dir/post.lua"
run "POST uncached, nginx + 2"       "$pn" -s "$dir/post.lua"
for r in a b; do
  pid=$(eval echo "\$pid_$r")
  echo "replica $r peak RSS: $(awk '/VmHWM/ {print $2, $3}' /proc/$pid/status)"
done
echo "redis used_memory: $(redis-cli -p "$rport" info memory | awk -F: '/^used_memory_human/ {print $2}' | tr -d '\r')"
