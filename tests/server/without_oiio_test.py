#!/usr/bin/env python3
"""probe-server without OpenImageIO at start, against real server processes: its NEEDED list
(readelf) and ldd's closure name no libOpenImageIO; after Radiance, OpenEXR and PFM uploads
its memory maps still hold none (/proc/PID/maps), a PNG upload loads it; a server that cannot
find libprobe_oiio.so (PROBE_OIIO_LIBRARY pointing at a missing file) still answers 201 for
.hdr, .exr and .pfm, and 415 unsupported_media for a PNG with a message naming what it cannot
read and why. Usage: without_oiio_test.py PROBE_SERVER SOURCE_DIR"""
import json, os, struct, subprocess, sys, tempfile

import real_server
from real_server import check, request

server_bin, source = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="probe-server-without-oiio-")
missing = os.path.join(work, "nowhere", "libprobe_oiio.so")


def Server(env_extra=None):
    return real_server.Server(server_bin, work, env_extra=env_extra)


needed = subprocess.run(["readelf", "-d", server_bin], capture_output=True, text=True, check=True).stdout
check("(NEEDED)" in needed and "OpenImageIO" not in needed,
      "probe-server's NEEDED list names no libOpenImageIO")
# Nor the GL stack: EGL, GLES and libpng come with libprobe_render.so (renderer_start_test.py).
for lib in ("libEGL", "libGLESv2", "libpng"):
    check(lib not in needed, f"probe-server's NEEDED list names no {lib}")
closure = subprocess.run(["ldd", server_bin], capture_output=True, text=True, check=True).stdout
check("libc.so" in closure and "OpenImageIO" not in closure,
      f"no libOpenImageIO among the {len(closure.splitlines())} libraries ldd lists")
check("libEGL" not in closure and "libGLESv2" not in closure,
      "no libEGL or libGLESv2 among the libraries ldd lists")

vals = [0.5 + 0.01 * (i % 13) for i in range(32 * 16 * 3)]
pfm = b"PF\n32 16\n-1.0\n" + struct.pack("<%df" % len(vals), *vals)
def read(rel):
    return open(os.path.join(source, rel), "rb").read()
ours = {"rooitou_park.hdr": read("web/probes/rooitou_park.hdr"),
        "tiny_zip_rgba.exr": read("tests/fuzz/corpus/decode/tiny_zip_rgba.exr"),
        "made.pfm": pfm}
png = read("web/probes/rooitou_park.png")

s = Server()
try:
    check(not s.maps("libOpenImageIO"), "an idle server has not loaded OpenImageIO")
    for name, body in ours.items():
        status, _ = request(s.port, "POST", "/v1/probes", body)
        check(status == 201, f"{name} uploaded: {status}")
    check(not s.maps("libOpenImageIO"), "Radiance, OpenEXR and PFM uploads did not load OpenImageIO")
    status, _ = request(s.port, "POST", "/v1/probes", png)
    check(status == 201 and s.maps("libOpenImageIO"), f"a PNG upload loads OpenImageIO and is read: {status}")
finally:
    s.stop()

s = Server({"PROBE_OIIO_LIBRARY": missing})
try:
    for name, body in ours.items():
        status, _ = request(s.port, "POST", "/v1/probes", body)
        check(status == 201, f"without libprobe_oiio.so, {name} is still read: {status}")
    status, body = request(s.port, "POST", "/v1/probes", png)
    error = json.loads(body).get("error", {}) if body.startswith(b"{") else {}
    check(status == 415 and error.get("code") == "unsupported_media"
          and "this build cannot read PNG/TIFF/JPEG: " in error.get("message", "")
          and missing in error.get("message", ""),
          f"without it a PNG is 415 unsupported_media saying why: {status} {body[:200]!r}")
    check(request(s.port, "GET", "/healthz")[0] == 200, "the server still answers /healthz")
finally:
    s.stop()

real_server.finish()
