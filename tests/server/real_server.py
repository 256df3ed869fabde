"""What the Python server tests share: their checks, one HTTP request, and a real probe-server
process on a free loopback port with a cache folder of its own (stopped with SIGTERM)."""
import http.client, json, os, signal, socket, subprocess, sys, tempfile, time

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def finish():
    """Prints the count of failed checks and exits 1 if there was one."""
    print(f"{len(failures)} failure(s)")
    sys.exit(1 if failures else 0)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def request(port, method, path, body=None):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    c.request(method, path, body=body, headers={"Content-Type": "application/octet-stream"})
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, data


class Server:
    """probe-server `binary` with `extra` arguments and `env_extra` added to its environment, its
    cache and log under a new folder of `work`; ready once /healthz answers 200 (asked every
    5 ms, so that a test sees the server's first answer), whose document is `health`."""

    def __init__(self, binary, work, *extra, env_extra=None, timeout=20):
        self.port = free_port()
        self.cache = tempfile.mkdtemp(dir=work)
        self.log = open(os.path.join(self.cache, "log"), "w")
        self.proc = subprocess.Popen(
            [binary, "--host", "127.0.0.1", "--port", str(self.port), "--cache-dir",
             os.path.join(self.cache, "c"), *extra], stdout=self.log, stderr=self.log,
            env=dict(os.environ, **(env_extra or {})))
        until = time.monotonic() + timeout
        while time.monotonic() < until:
            try:
                status, body = request(self.port, "GET", "/healthz")
                if status == 200:
                    self.health = json.loads(body)
                    return
            except OSError:
                time.sleep(0.005)
        raise RuntimeError("probe-server did not start")

    def maps(self, name):
        """Whether the process has a file whose path holds `name` mapped (/proc/PID/maps)."""
        return name in open(f"/proc/{self.proc.pid}/maps").read()

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
