#!/usr/bin/env bash
# By hand (not in CI: it needs a running dockerd and builds images for minutes): builds the
# probe-server image and runs both compose files with real containers, asserting
#   compose.yaml:          upload 201, restart, the probe served from the disk volume;
#   compose.replicas.yaml: upload through nginx 201, the probe on every replica (the one that
#                          did not take the upload answers X-Probe-Cache: redis), one replica
#                          killed and still served with no request over 0.5 s (nginx's 100 ms
#                          connect timeout, then the retry), Redis stopped (uploads 201,
#                          /healthz degraded), Redis back (/healthz ok).
# Where no registry is reachable (this project's machines), SMOKE_LOCAL_BASE=1 makes the base
# images locally: debian:12 from debootstrap (Debian's mirror), and redis:7-bookworm and
# nginx:1.22 as Debian's redis-server and nginx on it (stand-ins, not the official images).
#   apt-get install docker.io docker-compose debootstrap; dockerd &; docker/smoke.sh
set -euo pipefail
cd "$(dirname "$0")"
compose() { if docker compose version >/dev/null 2>&1; then docker compose "$@"; else docker-compose --compatibility "$@"; fi; }
fail() { echo "smoke: FAIL: $*"; exit 1; }
json() { python3 -c "import json,sys; j=json.load(sys.stdin); print($1)"; }
wait_ok() { for _ in $(seq 120); do curl -fs "$1/healthz" >/dev/null 2>&1 && return 0; sleep 1; done; fail "$1 never answered /healthz"; }

if [[ -n ${SMOKE_LOCAL_BASE:-} ]]; then
  if ! docker image inspect debian:12 >/dev/null 2>&1; then
    root=$(mktemp -d); debootstrap --variant=minbase bookworm "$root" http://deb.debian.org/debian >/dev/null
    tar -C "$root" -c . | docker import - debian:12 >/dev/null; rm -rf "$root"
  fi
  docker image inspect redis:7-bookworm >/dev/null 2>&1 || printf '%s\n' 'FROM debian:12' \
    'RUN apt-get update && apt-get install -y --no-install-recommends redis-server redis-tools && rm -rf /var/lib/apt/lists/*' \
    'CMD ["redis-server"]' | docker build -q -t redis:7-bookworm - >/dev/null
  docker image inspect nginx:1.22 >/dev/null 2>&1 || printf '%s\n' 'FROM debian:12' \
    'RUN apt-get update && apt-get install -y --no-install-recommends nginx && rm -rf /var/lib/apt/lists/*' \
    'CMD ["nginx", "-g", "daemon off;"]' | docker build -q -t nginx:1.22 - >/dev/null
fi
docker build --network host -q -f Dockerfile -t probe-lighting/probe-server:latest .. >/dev/null
probe=../web/probes/forest_slope.hdr
upload() {  # url file -> the status; the answer in /tmp/smoke-up.json, its head in .headers
  curl -s -o /tmp/smoke-up.json -D /tmp/smoke-up.headers -w '%{http_code}' -X POST \
    -H 'Content-Type: application/octet-stream' --data-binary @"$2" "$1/v1/probes"
}
uploaded_id() { json 'j["id"]' </tmp/smoke-up.json; }
header() {  # name -> its value in /dev/stdin (an HTTP head)
  tr -d '\r' | awk -F': ' -v n="$1" 'tolower($1)==tolower(n) {print $2}'
}

# One server with its disk cache in a volume.
export PORT=18481
trap 'compose -p smoke1 -f compose.yaml down -v >/dev/null 2>&1 || true; compose -p smoke2 -f compose.replicas.yaml down -v >/dev/null 2>&1 || true' EXIT
compose -p smoke1 -f compose.yaml up -d >/dev/null 2>&1
url=http://127.0.0.1:$PORT; wait_ok "$url"
[[ $(upload "$url" "$probe") == 201 ]] || fail "compose.yaml: upload"
id=$(uploaded_id)
compose -p smoke1 -f compose.yaml restart >/dev/null 2>&1; wait_ok "$url"
src=$(curl -s -D - -o /dev/null "$url/v1/probes/$id" | tr -d '\r' | awk -F': ' 'tolower($1)=="x-probe-cache" {print $2}')
[[ $src == disk ]] || fail "compose.yaml: after a restart the probe came from '$src', not the disk volume"
echo "smoke: compose.yaml ok (upload, restart, served from disk)"
compose -p smoke1 -f compose.yaml down -v >/dev/null 2>&1

# Replicas sharing Redis behind nginx.
export PORT=18482
compose -p smoke2 -f compose.replicas.yaml up -d >/dev/null 2>&1
url=http://127.0.0.1:$PORT; wait_ok "$url"
[[ $(upload "$url" "$probe") =~ ^20[01]$ ]] || fail "replicas: upload through nginx"
id=$(uploaded_id)
replicas=$(docker ps --filter name=smoke2 --format '{{.Names}}' | grep probe-server | sort)
[[ $(wc -l <<<"$replicas") -ge 2 ]] || fail "replicas: fewer than 2 replicas running"
# The replica that took the upload ($upstream_addr: the last one after a retry) answers from
# its memory; every other one from Redis.
took=$(header X-Upstream </tmp/smoke-up.headers | awk -F', ' '{print $NF}' | cut -d: -f1)
others=0
for r in $replicas; do
  ip=$(docker inspect -f '{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}' "$r")
  answer=$(docker exec "$r" curl -s -D - -o /dev/null "http://127.0.0.1:8080/v1/probes/$id")
  code=$(head -1 <<<"$answer" | awk '{print $2}')
  [[ $code == 200 ]] || fail "replicas: $r answers $code for the probe uploaded through nginx"
  if [[ $ip != "$took" ]]; then
    src=$(header X-Probe-Cache <<<"$answer")
    [[ $src == redis ]] || fail "replicas: $r (not the one that took the upload, $took) served it from '$src', not Redis"
    others=$((others + 1))
  fi
done
[[ $others -ge 1 ]] || fail "replicas: no replica other than $took ($replicas)"
docker kill "$(head -1 <<<"$replicas")" >/dev/null
# Every request still answered, none waiting on the dead replica for more than a moment.
worst=0
for _ in $(seq 40); do
  read -r code secs < <(curl -s -o /dev/null -w '%{http_code} %{time_total}\n' "$url/v1/probes/$id")
  [[ $code == 200 ]] || fail "replicas: $code through nginx with one replica killed"
  worst=$(python3 -c "print(max($worst, $secs))")
done
python3 -c "import sys; sys.exit(0 if $worst < 0.5 else 1)" ||
  fail "replicas: a request took ${worst}s with one replica killed"
echo "smoke: with a replica killed the worst of 40 requests took ${worst}s"
compose -p smoke2 -f compose.replicas.yaml stop redis >/dev/null 2>&1
{ printf '#?RADIANCE\n# smoke\n'; tail -c +12 "$probe"; } >/tmp/smoke-2.hdr
[[ $(upload "$url" /tmp/smoke-2.hdr) == 201 ]] || fail "replicas: upload with Redis stopped"
status=$(curl -s "$url/healthz" | json 'j["status"]')
[[ $status == degraded ]] || fail "replicas: /healthz '$status' with Redis stopped"
compose -p smoke2 -f compose.replicas.yaml start redis >/dev/null 2>&1
for _ in $(seq 30); do status=$(curl -s "$url/healthz" | json 'j["status"]'); [[ $status == ok ]] && break; sleep 1; done
[[ $status == ok ]] || fail "replicas: /healthz '$status' after Redis came back"
echo "smoke: compose.replicas.yaml ok (shared through Redis, a replica killed, Redis stopped and back)"
