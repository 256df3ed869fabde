# syntax=docker/dockerfile:1
# probe-server image: a build stage that runs the project's own scripts, and a slim runtime
# stage with only the shared libraries, the binary, the web page and the shaders.
#   docker build -f docker/Dockerfile -t probe-server .      (from the project root)
#   docker run -p 8080:8080 -v probe-cache:/var/cache/probe probe-server

FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The bootstrap script alone first, so that the package layer is cached across source edits.
COPY script/bootstrap script/bootstrap
RUN script/bootstrap && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build && JOBS="$(nproc)" script/build \
 && test -x build/bin/probe-server

FROM debian:12 AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# Runtime libraries only: OpenImageIO (loaded for PNG, TIFF, JPEG through libprobe_oiio.so),
# libpng, EGL/GLES (Mesa) for previews (loaded through libprobe_render.so), cpp-httplib,
# OpenSSL, hiredis (--cache redis://), and curl for the health check.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libopenimageio2.4 libpng16-16 libcpp-httplib0.11 libssl3 libhiredis0.14 \
      libegl1 libgles2 libegl-mesa0 libgl1-mesa-dri \
      curl ca-certificates \
 && rm -rf /var/lib/apt/lists/*
RUN groupadd --system --gid 10001 probe \
 && useradd --system --uid 10001 --gid probe --home-dir /nonexistent --shell /usr/sbin/nologin probe \
 && mkdir -p /var/cache/probe \
 && chown probe:probe /var/cache/probe
COPY --from=build /src/build/bin/probe-server /usr/local/bin/probe-server
# The wrappers of OpenImageIO and of the EGL renderer, beside the binary (where probe-server
# looks for them first).
COPY --from=build /src/build/bin/libprobe_oiio.so /usr/local/bin/libprobe_oiio.so
COPY --from=build /src/build/bin/libprobe_render.so /usr/local/bin/libprobe_render.so
COPY --from=build /src/web /usr/local/share/probe-lighting/web
COPY --from=build /src/shaders /usr/local/share/probe-lighting/shaders

ENV PROBE_HOST=0.0.0.0 \
    PROBE_PORT=8080 \
    PROBE_CACHE_DIR=/var/cache/probe \
    PROBE_WEB_ROOT=/usr/local/share/probe-lighting
VOLUME ["/var/cache/probe"]
EXPOSE 8080
USER probe:probe
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${PROBE_PORT:-8080}/healthz" >/dev/null || exit 1
# probe-server is PID 1: it stops cleanly on SIGTERM (docker stop).
ENTRYPOINT ["/usr/local/bin/probe-server"]
