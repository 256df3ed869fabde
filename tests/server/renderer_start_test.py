#!/usr/bin/env python3
"""probe-server's preview renderer starts after the server listens, against real server
processes: /healthz answers at once with "renderer": "starting" until the renderer is made, then
"ok" (real EGL: llvmpipe on a CPU machine), and only then does the process map
libprobe_render.so and libEGL (/proc/PID/maps); a preview asked as soon as the server answers
is rendered (200, a PNG), waiting for the renderer if it is still starting. With
`--renderer on-demand` /healthz says "on demand: not started" and nothing of the GL stack is
mapped until the first preview, which makes the renderer and is rendered. With
`--renderer none` the first answer already says "unavailable", nothing of the GL stack is ever
mapped and previews answer 503. A server that cannot find libprobe_render.so
(PROBE_RENDER_LIBRARY pointing at a missing file) says "unavailable: cannot load
libprobe_render.so: ..." naming it, answers previews 503 renderer_unavailable with that reason,
and still analyses. Usage: renderer_start_test.py PROBE_SERVER"""
import json, os, struct, sys, tempfile, time

import real_server
from real_server import check, request

server_bin = sys.argv[1]
work = tempfile.mkdtemp(prefix="probe-server-renderer-start-")
missing = os.path.join(work, "nowhere", "libprobe_render.so")


class Server(real_server.Server):
    """A real probe-server; `first` is the "renderer" of its first /healthz 200."""

    def __init__(self, *extra, env_extra=None):
        super().__init__(server_bin, work, *extra, env_extra=env_extra)
        self.first = self.health["renderer"]

    def renderer(self):
        return json.loads(request(self.port, "GET", "/healthz")[1])["renderer"]

    def settle(self, timeout=60):
        """Every "renderer" /healthz says, 10 ms apart, until it is not "starting"."""
        seen = [self.first]
        until = time.monotonic() + timeout
        while seen[-1] == "starting" and time.monotonic() < until:
            time.sleep(0.01)
            seen.append(self.renderer())
        return seen


vals = [0.5 + 0.01 * (i % 13) for i in range(32 * 16 * 3)]
pfm = b"PF\n32 16\n-1.0\n" + struct.pack("<%df" % len(vals), *vals)


def upload(s):
    status, body = request(s.port, "POST", "/v1/probes", pfm)
    return status, json.loads(body).get("id") if status == 201 else None


def error_of(body):
    return json.loads(body).get("error", {}) if body.startswith(b"{") else {}


# The default: the renderer starts in the background once the server listens.
s = Server()
try:
    check(s.first in ("starting", "ok"), f"the first /healthz says the renderer is starting or ok: {s.first!r}")
    # A preview as soon as the server answers: rendered once the renderer is made.
    status, probe_id = upload(s)
    check(status == 201, f"a probe uploaded while the renderer starts: {status}")
    before = s.renderer()
    status, png = request(s.port, "GET", f"/v1/probes/{probe_id}/preview.png?size=32")
    check(status == 200 and png.startswith(b"\x89PNG\r\n\x1a\n"),
          f"a preview asked while /healthz said {before!r} is rendered: {status} {png[:80]!r}")
    seen = s.settle()
    check(seen[-1] == "ok" and all(v == "starting" for v in seen[:-1]),
          f"/healthz says \"starting\" until the renderer is made, then \"ok\" ({len(seen)} polls, last {seen[-1]!r})")
    check(s.maps("libprobe_render.so") and s.maps("libEGL"),
          "the started renderer's process maps libprobe_render.so and libEGL")
finally:
    s.stop()

# --renderer on-demand: nothing of the GL stack until the first preview, which makes it.
s = Server("--renderer", "on-demand")
try:
    check(s.first == "on demand: not started", f"--renderer on-demand: /healthz says not started: {s.first!r}")
    status, probe_id = upload(s)
    check(status == 201 and not s.maps("libprobe_render.so") and not s.maps("libEGL"),
          f"--renderer on-demand: an analysis maps no libprobe_render.so or libEGL: {status}")
    status, png = request(s.port, "GET", f"/v1/probes/{probe_id}/preview.png?size=32")
    check(status == 200 and png.startswith(b"\x89PNG\r\n\x1a\n"),
          f"--renderer on-demand: the first preview makes the renderer and is rendered: {status}")
    check(s.renderer() == "ok" and s.maps("libprobe_render.so") and s.maps("libEGL"),
          "--renderer on-demand: then /healthz says ok and libprobe_render.so, libEGL are mapped")
finally:
    s.stop()

# --renderer none: nothing of the GL stack, ever.
s = Server("--renderer", "none")
try:
    check(s.first == "unavailable: no EGL display: EGL disabled (platform none)",
          f"--renderer none: the first /healthz already says why, never \"starting\": {s.first!r}")
    status, probe_id = upload(s)
    status, body = request(s.port, "GET", f"/v1/probes/{probe_id}/preview.png?size=32")
    check(status == 503 and error_of(body).get("code") == "renderer_unavailable",
          f"--renderer none: a preview answers 503 renderer_unavailable: {status} {body[:160]!r}")
    check(not s.maps("libprobe_render.so") and not s.maps("libEGL") and not s.maps("libGLESv2"),
          "--renderer none: libprobe_render.so, libEGL and libGLESv2 never mapped")
finally:
    s.stop()

# Without libprobe_render.so: previews 503 saying why, analyses as before.
s = Server(env_extra={"PROBE_RENDER_LIBRARY": missing})
try:
    seen = s.settle()
    check(seen[-1].startswith("unavailable: cannot load libprobe_render.so: ") and missing in seen[-1],
          f"without the library /healthz says it cannot load it, naming the path: {seen[-1]!r}")
    status, probe_id = upload(s)
    check(status == 201, f"without the library a probe is still analysed: {status}")
    status, body = request(s.port, "GET", f"/v1/probes/{probe_id}?frame=paper")
    check(status == 200 and b"matrices" in body, f"its document in another frame: {status}")
    status, body = request(s.port, "GET", f"/v1/probes/{probe_id}/preview.png?size=32")
    error = error_of(body)
    check(status == 503 and error.get("code") == "renderer_unavailable"
          and "libprobe_render.so" in error.get("message", "") and missing in error.get("message", ""),
          f"a preview answers 503 renderer_unavailable saying why: {status} {body[:240]!r}")
    check(not s.maps("libEGL"), "without the library libEGL is never mapped")
finally:
    s.stop()

real_server.finish()
