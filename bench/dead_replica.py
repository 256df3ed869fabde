#!/usr/bin/env python3
"""What a dead replica costs the requests behind nginx (by hand; not part of the tests).

Starts two real probe-server processes on loopback and Debian's nginx (`nginx -p DIR -c conf`)
with docker/nginx.conf (or --conf), its upstream pointed at both. After a warm-up, one replica
is killed (SIGKILL) and, with --blackhole, its port is taken by a listener that never accepts
and whose queue is full, so that connects to it get no answer at all: what a container whose
address is gone looks like inside a compose network (on loopback a killed process is refused
at once, which costs nothing). Then GET /healthz through nginx, one after another, for
--seconds: prints the worst, p99 and p50 latencies, how many took over 100 ms, and the
answers other than 200.

  bench/dead_replica.py --server build/bin/probe-server [--conf docker/nginx.conf] [--blackhole]
"""
import argparse
import http.client
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_healthz(port, limit=20.0):
    end = time.time() + limit
    while time.time() < end:
        try:
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=1)
            c.request("GET", "/healthz")
            if c.getresponse().status == 200:
                return True
        except OSError:
            pass
        time.sleep(0.05)
    return False


def nginx_conf(template, tmp, ports, port):
    conf = open(template).read()
    line = re.search(r"^\s*server probe-server:8080(.*);$", conf, flags=re.M)
    params = line.group(1)
    conf = conf.replace(line.group(0), "\n".join(
        f"    server 127.0.0.1:{p}{params};" for p in ports))
    conf = conf.replace("listen 8080;", f"listen 127.0.0.1:{port};")
    conf = re.sub(r"^pid .*;", f"pid {tmp}/nginx.pid;", conf, flags=re.M)
    conf = re.sub(r"^error_log .*;", f"error_log {tmp}/error.log;", conf, flags=re.M)
    conf = conf.replace("access_log /dev/stdout;", "access_log off;")
    conf = conf.replace("worker_processes auto;", "worker_processes 1;")
    temps = ("client_body", "proxy", "fastcgi", "uwsgi", "scgi")
    for d in temps:
        os.makedirs(os.path.join(tmp, d), exist_ok=True)
    conf = conf.replace("http {", "http {\n" + "".join(
        f"  {d}_temp_path {tmp}/{d};\n" for d in temps), 1)
    if os.geteuid() == 0:
        conf = "user root;\n" + conf
    path = os.path.join(tmp, "nginx.conf")
    open(path, "w").write(conf)
    return path


def blackhole(port):
    """A listener on `port` that never accepts, its queue filled: further SYNs are dropped."""
    l = socket.socket()
    l.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    l.bind(("127.0.0.1", port))
    l.listen(0)
    fillers = []
    for _ in range(4):
        s = socket.socket()
        s.setblocking(False)
        try:
            s.connect(("127.0.0.1", port))
        except BlockingIOError:
            pass
        fillers.append(s)
    time.sleep(0.2)
    return [l] + fillers


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True)
    ap.add_argument("--conf", default=os.path.join(os.path.dirname(__file__), "..", "docker",
                                                   "nginx.conf"))
    ap.add_argument("--nginx", default=shutil.which("nginx") or "/usr/sbin/nginx")
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--blackhole", action="store_true")
    a = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="dead-replica-")
    procs = []
    try:
        ports = [free_port(), free_port()]
        for i, p in enumerate(ports):
            procs.append(subprocess.Popen(
                [a.server, "--host", "127.0.0.1", "--port", str(p), "--cache-dir",
                 f"{tmp}/cache{i}", "--renderer", "none", "--access-log", "off"],
                stderr=open(f"{tmp}/server{i}.log", "w")))
        for p in ports:
            if not wait_healthz(p):
                sys.exit(f"a replica on {p} never answered")
        lb = free_port()
        conf = nginx_conf(a.conf, tmp, ports, lb)
        procs.append(subprocess.Popen([a.nginx, "-p", tmp, "-c", conf, "-e", f"{tmp}/error.log",
                                       "-g", "daemon off;"]))
        if not wait_healthz(lb):
            sys.exit("nginx never answered: " + open(f"{tmp}/error.log").read())

        conn = http.client.HTTPConnection("127.0.0.1", lb, timeout=30)

        def get():
            start = time.perf_counter()
            conn.request("GET", "/healthz")
            r = conn.getresponse()
            r.read()
            return time.perf_counter() - start, r.status

        for _ in range(100):
            get()
        procs[1].send_signal(signal.SIGKILL)
        procs[1].wait()
        holes = blackhole(ports[1]) if a.blackhole else []
        times, bad = [], 0
        end = time.time() + a.seconds
        while time.time() < end:
            t, status = get()
            times.append(t)
            bad += status != 200
            time.sleep(0.005)
        times.sort()
        ms = lambda q: times[min(len(times) - 1, int(q * len(times)))] * 1000
        print(f"conf={os.path.relpath(a.conf)} dead={'blackholed' if a.blackhole else 'killed'} "
              f"requests={len(times)} worst={times[-1] * 1000:.1f}ms p99={ms(0.99):.2f}ms "
              f"p50={ms(0.5):.2f}ms over100ms={sum(t > 0.1 for t in times)} non200={bad}")
        for h in holes:
            h.close()
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
