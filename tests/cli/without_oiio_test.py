#!/usr/bin/env python3
"""probe-sh without OpenImageIO at start: its NEEDED list (readelf) and its whole closure of
shared libraries (ldd) name no libOpenImageIO (nor libEGL, libGLESv2: preview_library_test.py); Radiance, OpenEXR and PFM inputs never load it
(the dynamic loader's own log, LD_DEBUG=files) and give the same document when the library
cannot be found (PROBE_OIIO_LIBRARY pointing at a missing file); a PNG loads it on first use,
and without it is refused with exit 3 and one line naming what cannot be read and why.
Usage: without_oiio_test.py PROBE_SH SOURCE_DIR"""
import json, os, struct, subprocess, sys, tempfile

exe, source = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="probe-sh-without-oiio-")
missing = os.path.join(work, "nowhere", "libprobe_oiio.so")
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(path, env_extra=None):
    env = dict(os.environ, **(env_extra or {}))
    p = subprocess.run([exe, path], capture_output=True, text=True, env=env)
    return p.returncode, p.stdout, p.stderr


def document(out):
    d = json.loads(out)
    d.pop("timings_ms", None)
    d.get("stats", {}).get("irradiance_error", {}).pop("ms", None)
    return d


needed = subprocess.run(["readelf", "-d", exe], capture_output=True, text=True, check=True).stdout
check("(NEEDED)" in needed, "readelf lists probe-sh's NEEDED libraries")
check("OpenImageIO" not in needed, "probe-sh's NEEDED list names no libOpenImageIO")
# Nor the GL stack: EGL, GLES and libpng come with libprobe_render.so, for --preview only.
for lib in ("libEGL", "libGLESv2", "libpng"):
    check(lib not in needed, f"probe-sh's NEEDED list names no {lib}")
closure = subprocess.run(["ldd", exe], capture_output=True, text=True, check=True).stdout
check("libc.so" in closure and "OpenImageIO" not in closure,
      f"no libOpenImageIO among the {len(closure.splitlines())} libraries ldd lists")
check("libEGL" not in closure and "libGLESv2" not in closure,
      "no libEGL or libGLESv2 among the libraries ldd lists")

# A PFM made here (rows bottom-up), and the repository's own .hdr, .exr and .png files.
pfm = os.path.join(work, "probe.pfm")
vals = [0.25 + 0.01 * (i % 17) for i in range(32 * 16 * 3)]
open(pfm, "wb").write(b"PF\n32 16\n-1.0\n" + struct.pack("<%df" % len(vals), *vals))
ours = [os.path.join(source, "web/probes/rooitou_park.hdr"),
        os.path.join(source, "tests/fuzz/corpus/decode/tiny_flat.hdr"),
        os.path.join(source, "tests/fuzz/corpus/decode/tiny_zip_rgba.exr"),
        os.path.join(source, "tests/fuzz/corpus/decode/tiny_half.exr"),
        os.path.join(source, "tests/fuzz/corpus/decode/tiny_dwaa.exr"), pfm]
png = os.path.join(source, "web/probes/rooitou_park.png")

for path in ours:
    name = os.path.basename(path)
    code, out, err = run(path, {"LD_DEBUG": "files"})
    check(code == 0 and "libOpenImageIO" not in err, f"{name}: read without loading OpenImageIO")
    code2, out2, err2 = run(path, {"PROBE_OIIO_LIBRARY": missing})
    check(code2 == 0 and document(out2) == document(out),
          f"{name}: the same document when libprobe_oiio.so cannot be found ({err2.strip()})")

code, out, err = run(png, {"LD_DEBUG": "files"})
check(code == 0 and "libOpenImageIO" in err, "a PNG loads OpenImageIO on first use and is read")
code, out, err = run(png, {"PROBE_OIIO_LIBRARY": missing})
lines = err.strip().splitlines()
check(code == 3 and len(lines) == 1 and "this build cannot read PNG/TIFF/JPEG: " in lines[0]
      and missing in lines[0], f"without the library a PNG exits 3 with one line: {err.strip()}")
tiled = os.path.join(source, "tests/fuzz/corpus/decode/tiny_piz_tiled.exr")
code, out, err = run(tiled, {"PROBE_OIIO_LIBRARY": missing})
check(code == 3 and "this build cannot read this .exr file" in err,
      f"a tiled .exr (not our reader's) says what it cannot read: {err.strip()}")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
