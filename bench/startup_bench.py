#!/usr/bin/env python3
"""Process start-up of probe-sh and probe-server as a user meets it: wall time and peak RSS of
whole processes, the median of N runs (21 by default), for `probe-sh --help`, probe-sh on
web/probes/rooitou_park.hdr (256 x 128), on a 1k Poly Haven .hdr (../shared, when present)
on a PNG (which loads OpenImageIO) and with --preview (which loads the EGL renderer), and
probe-server's time from exec to its first 200 on /healthz with its resident memory then, and
to the first /healthz whose renderer is no longer "starting" (it starts in the background once
the server listens) with its idle resident memory. Each binary folder given is measured in the
same run, interleaved, so that a baseline build and this one see the same machine.
Prints a Markdown table and the machine. Not a test: nothing here passes or fails.
Usage: bench/startup_bench.py [--runs N] BIN_DIR [BASELINE_BIN_DIR]"""
import argparse, json, os, platform, socket, statistics, subprocess, tempfile, time, urllib.request

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
shared = os.path.join(os.path.dirname(root), "shared")

ap = argparse.ArgumentParser()
ap.add_argument("--runs", type=int, default=21)
ap.add_argument("bins", nargs="+", help="build/bin folders: this build, then a baseline")
args = ap.parse_args()


def machine():
    model = "unknown CPU"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    return (f"{model}, {os.cpu_count()} cores, Linux {platform.release()}, "
            f"load average {os.getloadavg()[0]:.2f} at the start")


rss_file = f"/tmp/startup-bench-{os.getpid()}.rss"


def spawn(argv):
    """Spawns argv with its output discarded; wall milliseconds, exit status, rusage."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    t0 = time.perf_counter_ns()
    pid = os.posix_spawn(argv[0], argv, os.environ,
                         file_actions=[(os.POSIX_SPAWN_DUP2, devnull, 1),
                                       (os.POSIX_SPAWN_DUP2, devnull, 2)])
    _, status, usage = os.wait4(pid, 0)
    wall = (time.perf_counter_ns() - t0) / 1e6
    os.close(devnull)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(argv)} exited {os.waitstatus_to_exitcode(status)}")
    return wall, usage


def run_once(argv):
    """Wall milliseconds, peak RSS (MiB) and CPU milliseconds (user + system: less moved by
    other jobs on the cores than the wall time) of one process. Wall and CPU come from a
    direct spawn; the peak RSS from a second run under /usr/bin/time (%M), since a child of
    this Python process inherits its memory high-water mark across exec."""
    wall, usage = spawn(argv)
    cpu = (usage.ru_utime + usage.ru_stime) * 1e3
    spawn(["/usr/bin/time", "-f", "%M", "-o", rss_file, *argv])
    return wall, int(open(rss_file).read().split()[-1]) / 1024, cpu


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def healthz(port):
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=5) as r:
        return r.status, json.loads(r.read())


def vmrss(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def server_once(exe, cache, extra=()):
    """Two rows: milliseconds from exec to the first 200 on /healthz and VmRSS (MiB) then; and
    milliseconds to the first /healthz whose "renderer" is no longer "starting" (the renderer
    made, or known unavailable) with VmRSS 0.2 s after that (idle)."""
    port = free_port()
    t0 = time.perf_counter_ns()
    p = subprocess.Popen([exe, "--host", "127.0.0.1", "--port", str(port), "--cache-dir", cache,
                          *extra],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while True:
            try:
                status, health = healthz(port)
                if status == 200:
                    break
            except OSError:
                if p.poll() is not None:
                    raise RuntimeError(f"{exe} {' '.join(extra)} exited {p.returncode}")
                time.sleep(0.001)
        first = ((time.perf_counter_ns() - t0) / 1e6, vmrss(p.pid), None)
        while health.get("renderer") == "starting":
            time.sleep(0.001)
            health = healthz(port)[1]
        ready = (time.perf_counter_ns() - t0) / 1e6
        time.sleep(0.2)  # idle
        return first, (ready, vmrss(p.pid), None)
    finally:
        p.terminate()
        p.wait()


def on_demand(server):
    """Whether this probe-server has --renderer on-demand (a baseline may not)."""
    return "on-demand" in subprocess.run([server, "--help"], capture_output=True, text=True).stdout


def libraries(exe):
    out = subprocess.run(["ldd", exe], capture_output=True, text=True).stdout
    return len([l for l in out.splitlines() if l.strip()])


cases = [("probe-sh --help", ["--help"]),
         ("probe-sh rooitou_park.hdr (256 x 128)", [os.path.join(root, "web/probes/rooitou_park.hdr")])]
polyhaven = os.path.join(shared, "probes/polyhaven/adams_place_bridge_1k.hdr")
if os.path.exists(polyhaven):
    cases.append(("probe-sh adams_place_bridge_1k.hdr (1024 x 512)", [polyhaven]))
else:
    print(f"note: no {polyhaven}: the 1k Poly Haven row is left out")
cases.append(("probe-sh rooitou_park.png (PNG: loads OpenImageIO)",
              [os.path.join(root, "web/probes/rooitou_park.png")]))
preview_png = os.path.join(tempfile.mkdtemp(prefix="startup-bench-"), "preview.png")
cases.append(("probe-sh --preview --size 64 rooitou_park.hdr (loads EGL)",
              ["--preview", preview_png, "--size", "64", os.path.join(root, "web/probes/rooitou_park.hdr")]))

results = {}  # (case, bin) -> [(wall, rss, cpu)]
floor = "/bin/true (the harness's floor: spawn, exec, a minimal process)"
cache = os.path.join("/tmp", f"startup-bench-{os.getpid()}")
for i in range(args.runs):
    results.setdefault((floor, args.bins[0]), []).append(run_once(["/bin/true"]))
    for name, extra in cases:
        for b in args.bins:
            results.setdefault((name, b), []).append(run_once([os.path.join(b, "probe-sh"), *extra]))
    for b in args.bins:
        server = os.path.join(b, "probe-server")
        if os.path.exists(server):
            first, ready = server_once(server, f"{cache}-{i}-{len(results)}")
            results.setdefault(("probe-server start to the first /healthz 200, VmRSS then", b), []).append(first)
            results.setdefault(("probe-server start to renderer ready (/healthz renderer not \"starting\"), idle VmRSS", b), []).append(ready)
            # The same without the EGL renderer (Mesa's software rasteriser and LLVM): what of
            # the rest is start-up of its own.
            first, _ = server_once(server, f"{cache}-{i}-none-{len(results)}", ["--renderer", "none"])
            results.setdefault(("probe-server --renderer none, start to the first /healthz 200", b), []).append(first)
            if on_demand(server):
                _, idle = server_once(server, f"{cache}-{i}-lazy-{len(results)}", ["--renderer", "on-demand"])
                results.setdefault(("probe-server --renderer on-demand, start to /healthz, idle VmRSS before any preview", b), []).append(idle)

print(f"Machine: {machine()}; median of {args.runs} runs, whole processes.\n")
labels = ["this build" if i == 0 else "baseline" for i in range(len(args.bins))]
head = " | ".join(f"{l} ms | {l} CPU ms | {l} MiB" for l in labels)
print(f"| case | {head} |")
print("|---|" + "---:|---:|---:|" * len(args.bins))
for name in dict.fromkeys(k[0] for k in results):
    cells = []
    for b in args.bins:
        rows = results.get((name, b), [])
        if not rows:
            cells += ["-", "-", "-"]
            continue
        cpu = [r[2] for r in rows if r[2] is not None]
        cells += [f"{statistics.median(r[0] for r in rows):.1f}",
                  f"{statistics.median(cpu):.1f}" if cpu else "-",
                  f"{statistics.median(r[1] for r in rows):.1f}"]
    print(f"| {name} | " + " | ".join(cells) + " |")
print("\nShared libraries loaded at start (ldd): " + ", ".join(
    f"{l} probe-sh {libraries(os.path.join(b, 'probe-sh'))}" for l, b in zip(labels, args.bins)))
print("MiB: peak RSS (/usr/bin/time %M) for probe-sh; for probe-server VmRSS at its first /healthz 200,"
      " and 0.2 s after the renderer is ready (idle).")
print("CPU ms: user + system of the process (wait4).")
os.remove(rss_file)
