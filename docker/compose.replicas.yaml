# Scale-out: REPLICAS probe-server replicas sharing one Redis cache, behind nginx.
#   docker compose -f docker/compose.replicas.yaml up --build                 (2 replicas)
#   REPLICAS=4 docker compose -f docker/compose.replicas.yaml up --build
# http://127.0.0.1:${PORT:-8080}/ is nginx; each replica keeps its own memory LRU in front of
# Redis, so a probe computed by one replica is served by all of them without recomputing.
# Without Redis the replicas keep answering (computed locally, /healthz "degraded") and share
# again once it is back. nginx resolves the replicas' addresses when it starts: after changing
# REPLICAS on a running stack, restart nginx (docker compose ... restart nginx).
services:
  redis:
    image: redis:7-bookworm
    # A cache, not a database: no persistence; bounded, least recently used keys go first
    # (entries also expire PROBE_CACHE_TTL_S after their last read). Reachable only on the
    # compose network (no published port), so protected mode, which refuses every client not
    # on loopback when no password is set, is off (the official image builds it off; Debian's
    # redis-server has it on: the replicas saw "DENIED ... protected mode").
    command: ["redis-server", "--protected-mode", "no", "--save", "", "--appendonly", "no",
              "--maxmemory", "${REDIS_MAXMEMORY:-2gb}", "--maxmemory-policy", "allkeys-lru"]
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 10s
      timeout: 3s
      retries: 3

  probe-server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: probe-lighting/probe-server:latest
    deploy:
      replicas: ${REPLICAS:-2}
    environment:
      PROBE_CACHE: "redis://redis:6379"
      PROBE_CACHE_TTL_S: "604800"  # 7 days after the last read
      PROBE_CACHE_MB: "256"        # in-memory LRU per replica
      PROBE_CACHE_DIR: /tmp/probe-cache  # unused with Redis (the disk store is off)
      PROBE_MAX_UPLOAD_MB: "256"
      PROBE_QUEUE: "16"
      PROBE_DRAIN_TIMEOUT_S: "10"  # SIGTERM: requests under way get this long (then 503)
    read_only: true
    tmpfs:
      - /tmp
    depends_on:
      redis:
        condition: service_healthy
    restart: unless-stopped
    stop_grace_period: 15s         # past PROBE_DRAIN_TIMEOUT_S: the drain ends first
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 5s
      start_period: 10s
      retries: 3

  nginx:
    image: nginx:1.22
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    ports:
      - "127.0.0.1:${PORT:-8080}:8080"
    depends_on:
      probe-server:
        condition: service_healthy
    restart: unless-stopped
