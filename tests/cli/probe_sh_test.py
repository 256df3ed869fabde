#!/usr/bin/env python3
"""probe-sh end to end: builds its own inputs (PFM, raw .float), checks the document, the
frames, the exit codes and the reasons. Usage: probe_sh_test.py PROBE_SH SHARED_DIR"""
import json, math, os, re, struct, subprocess, sys, tempfile

exe, shared = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="probe-sh-test-")
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(*args):
    p = subprocess.run([exe, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def pfm(path, w, h, pixel):
    """Little-endian colour PFM; PFM rows run bottom-up, pixel(x, y) takes y from the top."""
    rows = []
    for y in reversed(range(h)):
        for x in range(w):
            rows.extend(pixel(x, y))
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (w, h) + struct.pack("<%df" % len(rows), *rows))


# A constant environment: L00 = 2 sqrt(pi) L, every other coefficient 0, E = pi L.
const = os.path.join(work, "const.pfm")
pfm(const, 64, 32, lambda x, y: (1.0, 0.5, 0.25))
code, out, err = run("--frame", "paper", const)
check(code == 0, "constant equirect accepted")
doc = json.loads(out) if code == 0 else {}
if doc:
    for key in ("id", "layout", "width", "height", "order", "frame", "coefficients",
                "irradiance", "matrices", "stats", "timings_ms"):
        check(key in doc, "document has " + key)
    check(doc["layout"] == "equirect" and doc["layout_guessed"] is True, "2:1 guessed as equirect")
    L00 = doc["coefficients"][0]
    check(all(abs(L00[c] / (2 * math.sqrt(math.pi) * v) - 1) < 1e-6 for c, v in enumerate((1, .5, .25))),
          "white furnace: L00 = 2 sqrt(pi) L")
    # Midpoint directions on a 64x32 grid: the others vanish to O(1/H^2), not to round-off.
    worst = max(abs(v) for k in doc["coefficients"][1:] for v in k) / L00[0]
    check(worst < 2e-3, f"other coefficients ~0 (largest {worst:.1e} of L00)")
    check(abs(doc["stats"]["solid_angle_sum"] - 4 * math.pi) < 1e-12, "solid angles sum to 4 pi")
    check("decode" in doc["timings_ms"] and "project" in doc["timings_ms"], "timings_ms has decode, project")
    import hashlib
    check(doc["id"] == hashlib.sha256(open(const, "rb").read()).hexdigest(), "id is SHA-256 of the file")
    m = doc["matrices"]["r"]
    E = sum(m[j * 4 + i] * v[i] * v[j] for v in [[0, 0, 1, 1]] for i in range(4) for j in range(4))
    check(abs(E - math.pi) < 2e-3 * math.pi, f"E(n) = pi L from the matrix ({E:.6f})")

# A probe lit only from +x (paper): L11 > 0 in paper, < 0 in threejs.
side = os.path.join(work, "side.pfm")
def lit_from_x(x, y):
    phi = 2 * math.pi * (x + .5) / 64 - math.pi
    theta = math.pi * (y + .5) / 32
    px = -math.cos(phi) * math.sin(theta)   # paper x = -three.js x
    return (max(px, 0.0),) * 3
pfm(side, 64, 32, lit_from_x)
_, p, _ = run("--frame", "paper", side)
_, t, _ = run("--frame", "threejs", side)
p, t = json.loads(p), json.loads(t)
check(p["coefficients"][3][0] > 0.1 and p["stats"]["dominant_direction"][0] > 0.9,
      "light from +x (paper) gives L11 > 0 and dominant direction +x")
flip = [1, 1, 1, -1, -1, 1, 1, -1, 1]
check(all(abs(t["coefficients"][k][0] - flip[k] * p["coefficients"][k][0]) < 1e-12 for k in range(9)),
      "threejs = paper with L11, L2-2, L21 negated")
_, o1, _ = run("--order", "1", side)
check(len(json.loads(o1)["coefficients"]) == 4, "order 1 gives 4 coefficients")

# Raw .float, big-endian by default for a .float file, little-endian on request.
bef, lef = os.path.join(work, "p.float"), os.path.join(work, "le.float")
vals = [0.5] * (8 * 8 * 3)
open(bef, "wb").write(struct.pack(">%df" % len(vals), *vals))
open(lef, "wb").write(struct.pack("<%df" % len(vals), *vals))
c1, o, _ = run("--frame", "paper", bef)
c2, o2, _ = run("--frame", "paper", "--encoding", "float-le", lef)
check(c1 == 0 and c2 == 0 and json.loads(o)["layout"] == "angular", "raw .float decoded as angular")
if c1 == 0 and c2 == 0:
    check(json.loads(o)["coefficients"][0] == json.loads(o2)["coefficients"][0], "big- and little-endian agree")
    # The default projection sums float lanes flushed to double per row: ~1e-7 relative.
    check(abs(json.loads(o)["coefficients"][0][0] / (2 * math.sqrt(math.pi) * .5) - 1) < 1e-6,
          "constant angular map white furnace")

# Refusals: exit 2 for usage, 3 for rejected input, a reason on stderr each time.
rand = os.path.join(work, "random.bin"); open(rand, "wb").write(os.urandom(50000))
empty = os.path.join(work, "empty.hdr"); open(empty, "wb").close()
nan = os.path.join(work, "nan.pfm"); pfm(nan, 8, 4, lambda x, y: (float("nan") if x == 3 else 1.0, 1, 1))
square = os.path.join(work, "square.pfm"); pfm(square, 8, 8, lambda x, y: (1, 1, 1))
odd = os.path.join(work, "odd.pfm"); pfm(odd, 10, 7, lambda x, y: (1, 1, 1))
bomb = os.path.join(work, "bomb.hdr")
open(bomb, "wb").write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n" + bytes(4096))
for want, args, what in [
        (3, [rand], "random bytes"), (3, [empty], "empty file"), (3, [nan], "NaN pixels"),
        (3, [os.path.join(work, "missing.exr")], "missing file"),
        (3, ["--layout", "equirect", square], "1:1 forced to equirect"),
        (3, [odd], "aspect ratio of no layout"), (3, [bomb], "10^10-pixel header"),
        (2, ["--order", "3", const], "order 3"), (2, ["--layout", "bogus", const], "unknown layout"),
        (2, ["--frame", "opengl", const], "unknown frame"), (2, ["--bogus", const], "unknown option"),
        (2, ["--layout", "faces", const], "faces with one file"), (2, [], "no file"),
        (2, ["--layout", "faces", const, const], "faces with two files"),
        (2, ["--preview", os.path.join(work, "x.png"), const, const], "--preview with two probes"),
        (2, ["--output", os.path.join(work, "o"), const], "--output with one probe")]:
    code, _, err = run(*args)
    check(code == want and err.strip() != "" and len(err.strip().splitlines()) == 1,
          f"{what}: exit {code} (want {want}), reason: {err.strip()[:90]}")
# An input that cannot be read: one line with the system's reason, never a C++ library's words.
missing = os.path.join(work, "missing.hdr")
locked = os.path.join(work, "locked.hdr"); open(locked, "wb").write(open(const, "rb").read())
os.chmod(locked, 0)
folder = os.path.join(work, "a-folder"); os.mkdir(folder)
reasons = [(missing, "No such file or directory")]
as_user = []  # root reads a file of mode 000: the permission case runs as nobody then
if os.geteuid() == 0 and os.path.exists("/usr/bin/setpriv"):
    os.chmod(work, 0o755)
    as_user = ["/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
if os.geteuid() != 0 or as_user:
    reasons.append((locked, "Permission denied"))
else:
    print("skip the permission case: running as root without setpriv to drop to another user")
for path, reason in reasons:
    p = subprocess.run([*(as_user if path == locked else []), exe, path], capture_output=True, text=True)
    code, err = p.returncode, p.stderr
    line = err.strip()
    check(code == 3 and line == f"probe-sh: cannot read {path}: {reason}",
          f"unreadable {os.path.basename(path)}: exit {code}, '{line[:100]}'")
    check("basic_filebuf" not in err and "std::" not in err, f"no library words for {os.path.basename(path)}")
code, _, err = run(folder)  # a directory is an input of its own: its images
check(code == 2 and err.strip() == f"probe-sh: no images in the directory {folder}",
      f"an empty directory: exit {code}, '{err.strip()[:100]}'")
code, _, err = run("--preview", os.path.join(work, "p.png"), "--size", "99999", const)
check(code == 2 and "for --size:" in err, f"a preview option's range error names --size ({err.strip()[:80]})")

code, out, _ = run("--nonfinite", "zero", nan)
check(code == 0 and json.loads(out)["stats"]["nonfinite_pixels"] == 4, "nonfinite=zero counts and accepts")
code, out, _ = run("--help")
check(code == 0 and "--layout" in out and "--frame" in out, "--help lists the options")

# --preview: the same image as the server's preview.png (headless EGL), written whole.
def srgb8(x):
    x = min(max(x, 0.0), 1.0)
    return round(255 * (12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055))

png = os.path.join(work, "side.png")
code, out, err = run("--preview", png, "--size", "33", "--exposure", "-1", side)
check(code == 0 and os.path.getsize(png) > 0, f"--preview writes a PNG ({err.strip()[:80]})")
if code == 0:
    M = json.loads(out)["matrices"]
    ppm = os.path.join(work, "side.ppm")
    subprocess.run(["oiiotool", png, "--ch", "R,G,B", "-d", "uint8", "-o", ppm], check=True)
    raw = open(ppm, "rb").read().split(b"\n", 3)[3]
    worst = 0
    for i in range(2, 33, 5):
        for j in range(2, 33, 5):
            x, y = (j + .5) / 33 * 2 - 1, 1 - (i + .5) / 33 * 2
            if x * x + y * y > 0.9:
                continue
            v = [x, y, math.sqrt(1 - x * x - y * y), 1]
            for c, ch in enumerate("rgb"):
                E = sum(M[ch][b * 4 + a] * v[a] * v[b] for a in range(4) for b in range(4))
                worst = max(worst, abs(raw[(i * 33 + j) * 3 + c] - srgb8(0.5 * E / math.pi)))
    check(worst <= 1, f"--preview pixels = sRGB(2^EV E(n)/pi) (worst {worst}/255)")
# The default exposure is auto, as for preview.png; an explicit EV wins.
shots = {}
for name, args in (("default", []), ("auto", ["--exposure", "auto"]), ("zero", ["--exposure", "0"])):
    out_png = os.path.join(work, f"exposure_{name}.png")
    c, _, e = run("--preview", out_png, "--size", "33", *args, side)
    shots[name] = open(out_png, "rb").read() if c == 0 else None
check(shots["default"] is not None and shots["default"] == shots["auto"], "--preview without --exposure is --exposure auto")
check(shots["zero"] is not None and shots["zero"] != shots["default"], "--exposure 0 wins over the default")
code, _, err = run("--preview", png, "--size", "4097", side)
check(code == 2, f"--preview --size 4097 is a usage error ({err.strip()[:60]})")

# --rotate: refusals with the usual words and exit 2; 360 is the default's coefficients; the
# document names the rotation.
for bad in ("nan", "inf", "400", "-360.5", "ten"):
    code, _, err = run("--rotate", bad, side)
    check(code == 2 and f"option --rotate {bad} is not allowed; use a finite number of degrees in [-360, 360]" in err,
          f"--rotate {bad} is a usage error with the allowed range ({err.strip()[:80]})")
code0, out0, _ = run(side)
code360, out360, _ = run("--rotate", "360", side)
check(code0 == 0 and code360 == 0 and json.loads(out360)["coefficients"] == json.loads(out0)["coefficients"],
      "--rotate 360 gives the coefficients of --rotate 0")
check("rotation" not in json.loads(out0) and json.loads(out360)["rotation"]["degrees"] == 360,
      "the document names a rotation only when one was asked")
code, out, _ = run("--rotate", "90", side)
turned = json.loads(out) if code == 0 else {}
if turned:
    # Lit from +x (paper) = -x (threejs): turned by +90 degrees about +Y, -x goes to +z.
    L1 = turned["coefficients"]
    check(L1[2][0] > 0 and abs(L1[3][0]) < 1e-9 * abs(L1[2][0]) + 1e-12,
          "--rotate 90 turns the threejs -x light to +z (L10 > 0, L11 = 0)")

# --sun: 0|1 only; sun=1 adds sun (or null with a reason), residual and stats.sun.
code, _, err = run("--sun", "2", side)
check(code == 2 and "option --sun 2 is not allowed; use 0|1" in err, f"--sun 2 is a usage error ({err.strip()[:60]})")
code, out, _ = run("--sun", "1", side)
d = json.loads(out) if code == 0 else {}
check(code == 0 and "sun" in d and "residual" in d and "reason" in d["stats"]["sun"],
      "--sun 1 adds sun, residual and stats.sun.reason")
check("sun" not in json.loads(out0) and "residual" not in json.loads(out0), "without --sun the document is as before")

# --model auto --max-error E: the document says the choice; the side light is smooth, so order 2
# meets a loose E and its coefficients are those of --order 2; order/sun beside it, a bad E, and
# --max-error without --model auto are usage errors.
code, out, _ = run("--help")
check("--model M" in out and "--max-error E" in out, "--help lists --model and --max-error")
code, out, err = run("--model", "auto", "--max-error", "0.5", side)
d = json.loads(out) if code == 0 else {}
m = d.get("model", {})
check(code == 0 and len(m.get("candidates", [])) == 3 and m.get("max_error") == 0.5 and m.get("met") is True,
      f"--model auto --max-error 0.5: model with three candidates ({err.strip()[:80]})")
if m:
    errors = [c["irradiance_error"] for c in m["candidates"]]
    first = next(c for c in m["candidates"] if c["available"] and c["irradiance_error"] <= 0.5)
    check(m["chosen"]["order"] == first["order"] and m["chosen"]["sun"] == first["sun"],
          f"the first candidate within 0.5 is chosen ({errors})")
    code, fixed, _ = run("--order", str(first["order"]), "--sun", "1" if first["sun"] else "0", side)
    check(json.loads(fixed)["coefficients"] == d["coefficients"], "its coefficients are those of the fixed request")
for args, words in ((["--model", "auto", "--order", "2"], "option --order 2 is not allowed with model=auto"),
                    (["--model", "auto", "--sun", "1"], "option --sun 1 is not allowed with model=auto"),
                    (["--model", "auto", "--max-error", "0"], "option --max-error 0 is not allowed; use a relative irradiance error in (0, 1]"),
                    (["--max-error", "0.1"], "option --max-error 0.1 applies only with model=auto"),
                    (["--model", "best"], "option --model best is not allowed; use fixed|auto")):
    code, _, err = run(*args, side)
    check(code == 2 and words in err, f"{' '.join(args)} is a usage error ({err.strip()[:70]})")
check("model" not in json.loads(out0), "without --model the document has no model")
# The exports follow the choice: the gallery's rooitou_park (in the repository) takes the sun
# at 0.05, so its glTF carries the light; at 0.5 order 2 alone does, without it.
gallery = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "web", "probes", "rooitou_park.hdr")
for e, light in (("0.05", True), ("0.5", False)):
    code, out, _ = run("--model", "auto", "--max-error", e, "--format", "gltf", gallery)
    used = json.loads(out).get("extensionsUsed", []) if code == 0 else []
    check(code == 0 and ("KHR_lights_punctual" in used) == light,
          f"--model auto --max-error {e} --format gltf: the sun light {'in' if light else 'not in'} the export ({used})")
probe = os.path.join(shared, "probes/polyhaven/rooitou_park_1k.hdr")
if os.path.isfile(probe):
    code, out, _ = run("--model", "auto", "--max-error", "0.05", probe)
    d = json.loads(out) if code == 0 else {}
    check(code == 0 and d["model"]["chosen"] == {**d["model"]["chosen"], "order": 2, "sun": True} and d["sun"],
          "rooitou_park_1k at --max-error 0.05 takes the sun")
else:
    print("skip ../shared/probes is absent: rooitou_park_1k not checked")

# --precision: float|double only; double lanes make the constant environment's other
# coefficients vanish to double round-off (exact texel integrals), float lanes to ~1e-8; only a
# double document says its precision; a batch carries it to every line.
for bad in ("quad", "Double", "64"):
    code, _, err = run("--precision", bad, const)
    check(code == 2 and f"option --precision {bad} is not allowed; use float|double" in err,
          f"--precision {bad} is a usage error naming float|double ({err.strip()[:70]})")
precise = {}
for word in ("float", "double"):
    code, out, _ = run("--frame", "paper", "--precision", word, const)
    precise[word] = json.loads(out) if code == 0 else {}
if precise["float"] and precise["double"]:
    rest = {w: max(abs(v) for k in d["coefficients"][1:] for v in k) / d["coefficients"][0][0]
            for w, d in precise.items()}
    check(rest["double"] < 1e-13 < rest["float"],
          f"--precision double: the constant's other coefficients {rest['double']:.1e} of L00 (float {rest['float']:.1e})")
    check("precision" not in precise["float"] and precise["double"].get("precision") == "double",
          "only --precision double is said in the document")
    check(precise["float"]["coefficients"] == json.loads(run("--frame", "paper", const)[1])["coefficients"],
          "--precision float is the default")
code, out, _ = run("--quiet", "--precision", "double", const, side)
lines = [json.loads(line) for line in out.splitlines()] if code == 0 else []
check(len(lines) == 2 and all(l.get("precision") == "double" for l in lines),
      "a batch with --precision double: every line is double")

# Six faces from ../shared (skipped with a message when absent).
cube = os.path.join(shared, "probes/debevec/grace_cube")
if os.path.isdir(cube):
    faces = [os.path.join(cube, f + ".exr") for f in ("px", "nx", "py", "ny", "pz", "nz")]
    code, out, _ = run("--layout", "faces", "--frame", "paper", *faces)
    d = json.loads(out) if code == 0 else {}
    check(code == 0 and d["layout"] == "faces" and d["width"] == 256, "six faces accepted")
    import hashlib
    check(d.get("id") == hashlib.sha256(b"".join(open(f, "rb").read() for f in faces)).hexdigest(),
          "faces id = SHA-256 of the six files concatenated")
else:
    print("SKIP six faces: " + cube + " is absent")

# Many probes in one run: files, a directory, standard input; one JSON line each in input order.
import pty, shutil
batch = os.path.join(work, "batch"); os.mkdir(batch)
for i in range(5):
    pfm(os.path.join(batch, f"p{i}.pfm"), 16, 8, lambda x, y, i=i: (1.0 + i, 0.5, 0.25 + 0.01 * x))
open(os.path.join(batch, "broken.hdr"), "wb").write(b"#?RADIANCE\nnot really")
open(os.path.join(batch, "notes.txt"), "w").write("not an image: skipped")
single = {f"p{i}.pfm": json.loads(run(os.path.join(batch, f"p{i}.pfm"))[1]) for i in range(5)}
code, out, err = run(batch)
lines = [json.loads(line) for line in out.splitlines()]
names = [os.path.basename(l["input"]) for l in lines]
check(code == 3, f"a directory with one bad image exits 3 (got {code})")
check(names == ["broken.hdr"] + [f"p{i}.pfm" for i in range(5)], f"one line per image, sorted: {names}")
check(list(lines[0].keys()) == ["input", "error"] and lines[0]["error"]["code"] == "unsupported_media",
      f"the bad one's line: {out.splitlines()[0][:100]}")
check(all(l["coefficients"] == single[os.path.basename(l["input"])]["coefficients"] for l in lines[1:]),
      "each line has the coefficients of that file run alone")
check(re.fullmatch(r"6 probes, 1 failed, [0-9.]+ s\n", err) is not None, f"summary on stderr: {err!r}")
code, out, err = run("--quiet", "--jobs", "1", *[os.path.join(batch, f"p{i}.pfm") for i in (3, 1)])
check(code == 0 and err == "" and [os.path.basename(json.loads(l)["input"]) for l in out.splitlines()] == ["p3.pfm", "p1.pfm"],
      "files in the order given, --quiet prints nothing on stderr")
p = subprocess.run([exe, "-"], input=open(const, "rb").read(), capture_output=True)
check(p.returncode == 0 and json.loads(p.stdout)["coefficients"] == json.loads(run(const)[1])["coefficients"],
      "- reads the probe's bytes from standard input")
outdir = os.path.join(work, "out")
code, out, err = run("--output", outdir, "--format", "threejs", batch)
check(code == 3 and sorted(os.listdir(outdir)) == [f"p{i}.threejs.json" for i in range(5)],
      f"--output DIR writes one file per probe: {sorted(os.listdir(outdir)) if os.path.isdir(outdir) else None}")
check([json.loads(l)["input"] for l in out.splitlines()] == [os.path.join(batch, "broken.hdr")],
      "--output: stdout keeps the error lines only")
check(json.loads(open(os.path.join(outdir, "p2.threejs.json")).read())["object"]["type"] == "LightProbe",
      "--output files hold the chosen format")
# A directory of six faces is one probe, the same as the six files with --layout faces.
facedir = os.path.join(work, "faces"); os.mkdir(facedir)
for k, f in enumerate(("px", "nx", "py", "ny", "pz", "nz")):
    pfm(os.path.join(facedir, f"room_{f}.pfm"), 8, 8, lambda x, y, k=k: (0.1 * (k + 1), 0.2, 0.3))
facefiles = [os.path.join(facedir, f"room_{f}.pfm") for f in ("px", "nx", "py", "ny", "pz", "nz")]
code6, out6, _ = run("--layout", "faces", *facefiles)
code, out, err = run(facedir, batch + "/p0.pfm")
lines = [json.loads(line) for line in out.splitlines()]
check(code == 0 and len(lines) == 2 and lines[0]["layout"] == "faces" and code6 == 0 and
      lines[0]["coefficients"] == json.loads(out6)["coefficients"],
      "a directory of px..nz is one probe, as --layout faces with its six files")
# A progress bar on a terminal (count, rate, time left), nothing of it when stderr is a file.
master, slave = pty.openpty()
p = subprocess.Popen([exe, batch], stdout=subprocess.DEVNULL, stderr=slave)
os.close(slave)
tty = b""
while True:
    try:
        chunk = os.read(master, 4096)
    except OSError:
        break
    if not chunk:
        break
    tty += chunk
p.wait()
os.close(master)
text = tty.decode(errors="replace")
check("6/6 probes" in text and "/s" in text and "left" in text and "6 probes, 1 failed" in text,
      f"progress bar on a terminal: {text[-120:]!r}")

# A path that is a pipe (a FIFO, /dev/stdin from a pipe, bash's <(...)): read once, to its end.
import hashlib, threading
fifo = os.path.join(work, "probe.fifo")
os.mkfifo(fifo)
def run_through_fifo(source):
    """probe-sh on the FIFO while another thread writes the bytes of `source` into it."""
    def feed():
        with open(fifo, "wb") as f:
            f.write(open(source, "rb").read())
    writer = threading.Thread(target=feed)
    writer.start()
    result = run(fifo)
    writer.join()
    return result
code, out, err = run_through_fifo(const)
check(code == 0 and json.loads(out)["coefficients"] == json.loads(run(const)[1])["coefficients"],
      f"a FIFO's bytes are read once, whole: the file's coefficients ({err.strip()[:80]})")

# A regular file is mapped, not copied: its id is the SHA-256 of the file's bytes, and a FIFO of
# the same bytes (read into a buffer) gives the same id.
probe_file = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "web", "probes", "rooitou_park.hdr")
code, out, err = run(probe_file)
want = hashlib.sha256(open(probe_file, "rb").read()).hexdigest()
check(code == 0 and json.loads(out)["id"] == want, f"a mapped file's id is its SHA-256 ({err.strip()[:80]})")
code, fifo_out, err = run_through_fifo(probe_file)
check(code == 0 and json.loads(fifo_out)["id"] == want and
      json.loads(fifo_out)["coefficients"] == json.loads(out)["coefficients"],
      f"the same bytes through a FIFO: the same id and coefficients ({err.strip()[:80]})")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
