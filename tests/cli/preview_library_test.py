#!/usr/bin/env python3
"""probe-sh loads the GL stack for --preview only: an analysis never loads libprobe_render.so,
libEGL or libGLESv2 (the dynamic loader's own log, LD_DEBUG=files); --preview loads them and
writes a PNG. When the library cannot be found (PROBE_RENDER_LIBRARY pointing at a missing
file) an analysis gives the same document, and --preview exits 3 with one line naming the
library, the path and why, writing no file; a file that is not the library (another shared
library) is refused as such. Usage: preview_library_test.py PROBE_SH SOURCE_DIR"""
import json, os, subprocess, sys, tempfile

exe, source = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="probe-sh-preview-library-")
missing = os.path.join(work, "nowhere", "libprobe_render.so")
probe = os.path.join(source, "web/probes/rooitou_park.hdr")
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(args, env_extra=None):
    env = dict(os.environ, **(env_extra or {}))
    p = subprocess.run([exe, *args], capture_output=True, text=True, env=env)
    return p.returncode, p.stdout, p.stderr


def loaded(log):
    """The shared objects the dynamic loader opened (LD_DEBUG=files), by file name."""
    names = set()
    for line in log.splitlines():
        if "file=" in line and " [" in line.split("file=", 1)[1]:
            names.add(os.path.basename(line.split("file=", 1)[1].split(" [", 1)[0]))
    return names


def document(out):
    d = json.loads(out)
    d.pop("timings_ms", None)
    d.get("stats", {}).get("irradiance_error", {}).pop("ms", None)
    return d


code, out, err = run([probe], {"LD_DEBUG": "files"})
libs = loaded(err)
check(code == 0 and "libc.so.6" in libs, f"an analysis runs and the loader's log names libc ({len(libs)} objects)")
check(not any(n.startswith(("libprobe_render", "libEGL", "libGLESv2")) for n in libs),
      "an analysis loads no libprobe_render.so, libEGL or libGLESv2")

png = os.path.join(work, "preview.png")
code, _, err = run(["--preview", png, "--size", "16", probe], {"LD_DEBUG": "files"})
libs = loaded(err)
check(code == 0 and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n", "--preview writes a PNG")
check("libprobe_render.so" in libs and any(n.startswith("libEGL.so") for n in libs),
      "--preview loads libprobe_render.so and libEGL")

code, plain, _ = run([probe])
code2, without, err2 = run([probe], {"PROBE_RENDER_LIBRARY": missing})
check(code == 0 and code2 == 0 and document(without) == document(plain),
      f"without the library an analysis gives the same document ({err2.strip()})")

absent = os.path.join(work, "absent.png")
code, out, err = run(["--preview", absent, probe], {"PROBE_RENDER_LIBRARY": missing})
lines = err.strip().splitlines()
check(code == 3 and len(lines) == 1 and out == "" and not os.path.exists(absent)
      and "no EGL renderer for --preview: cannot load libprobe_render.so: " in lines[0]
      and missing in lines[0],
      f"without the library --preview exits 3 with one line and writes nothing: {err.strip()}")

other = os.path.join(os.path.dirname(exe), "libprobe_oiio.so")
if os.path.exists(other):
    code, _, err = run(["--preview", absent, probe], {"PROBE_RENDER_LIBRARY": other})
    check(code == 3 and f"{other}: not a libprobe_render.so of this build" in err,
          f"another shared library is refused as not the renderer's: {err.strip()}")
else:
    print(f"note: no {other} to stand for a wrong library; that case is left out")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
