#!/usr/bin/env python3
"""probe-sh's batch mode (a benchmark, not a test): N distinct 1024x512 Radiance .hdr probes
analysed in one run (`probe-sh DIR`), against N runs of one probe each, in the same run; and one
8192x4096 probe (streamed) for the memory bound. Wall time and peak RSS from /usr/bin/time,
median of RUNS runs each; the machine named. The probes are written here, flat RGBE (no RLE),
each with its own content.
  bench/batch.py [N=100] [RUNS=3]      (BUILD_DIR names the build, default build)"""
import os, platform, shutil, statistics, subprocess, sys, tempfile, time

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
exe = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "bin", "probe-sh")
if not os.path.exists(exe) or not os.path.exists("/usr/bin/time"):
    sys.exit("batch.py: needs a build (build/bin/probe-sh) and /usr/bin/time (apt-get install time)")


def write_hdr(path, width, height, seed):
    """A flat RGBE image whose rows vary with the row and with `seed` (distinct bytes)."""
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (height, width))
        for y in range(height):
            r, g, b = 64 + (y + seed) % 128, 64 + (y * 3 + seed * 7) % 128, 64 + (seed * 13) % 128
            f.write(bytes((r, g, b, 128)) * width)


def machine():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} hardware threads, {platform.system()} {platform.release()}"


def measured(command):
    """(wall seconds, max RSS MiB) of one run of `command` under /usr/bin/time."""
    start = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M", *command], stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        sys.exit(f"batch.py: {' '.join(command)} failed: {p.stderr[-300:]}")
    return wall, int(p.stderr.strip().splitlines()[-1]) / 1024


work = tempfile.mkdtemp(prefix="probe-batch-bench-")
try:
    probes = os.path.join(work, "probes")
    os.mkdir(probes)
    for i in range(n):
        write_hdr(os.path.join(probes, f"probe_{i:03d}.hdr"), 1024, 512, i)
    files = sorted(os.path.join(probes, f) for f in os.listdir(probes))
    big = os.path.join(work, "big_8k.hdr")
    write_hdr(big, 8192, 4096, 1)

    rows = []
    batch = [measured([exe, "--quiet", probes]) for _ in range(runs)]
    rows.append((f"{n} probes, one run (probe-sh DIR)", statistics.median(w for w, _ in batch),
                 max(r for _, r in batch)))
    singles = []
    for _ in range(runs):
        start = time.perf_counter()
        peak = 0.0
        for f in files:
            peak = max(peak, measured([exe, f])[1])
        singles.append((time.perf_counter() - start, peak))
    rows.append((f"{n} runs of one probe each", statistics.median(w for w, _ in singles),
                 max(r for _, r in singles)))
    one = [measured([exe, files[0]]) for _ in range(runs)]
    rows.append(("one 1k probe", statistics.median(w for w, _ in one), max(r for _, r in one)))
    eight = [measured([exe, big]) for _ in range(runs)]
    rows.append(("one 8192x4096 probe (streamed)", statistics.median(w for w, _ in eight),
                 max(r for _, r in eight)))
    helps = [measured([exe, "--help"]) for _ in range(max(runs, 5))]
    rows.append(("probe-sh --help", statistics.median(w for w, _ in helps), max(r for _, r in helps)))

    print(f"probe-sh batch bench, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {machine()}")
    print(f"median of {runs} runs each (wall, including process starts); peak RSS the largest seen\n")
    print("| what | wall | peak RSS |")
    print("|---|---|---|")
    for what, wall, rss in rows:
        print(f"| {what} | {wall:.3f} s | {rss:.0f} MiB |")
finally:
    shutil.rmtree(work, ignore_errors=True)
