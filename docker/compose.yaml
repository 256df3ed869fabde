# docker compose -f docker/compose.yaml up --build
services:
  probe-server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: probe-lighting/probe-server:latest
    ports:
      - "127.0.0.1:${PORT:-8080}:8080"
    environment:
      PROBE_CACHE_MB: "256"        # in-memory LRU
      PROBE_DISK_CACHE_MB: "4096"  # on-disk store in the volume below
      PROBE_MAX_UPLOAD_MB: "256"
      PROBE_QUEUE: "16"
      PROBE_DRAIN_TIMEOUT_S: "10"  # SIGTERM: requests under way get this long (then 503)
    volumes:
      - probe-cache:/var/cache/probe
    read_only: true                # everything it writes goes to the cache volume
    tmpfs:
      - /tmp
    restart: unless-stopped
    stop_grace_period: 15s         # past PROBE_DRAIN_TIMEOUT_S: the drain ends first
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 5s
      start_period: 10s
      retries: 3

volumes:
  probe-cache:
