#!/usr/bin/env python3
"""What can be checked of docker/ without a container engine (none runs on this machine):

- both compose files parse; every PROBE_* variable they or the Dockerfile set is one that
  `probe-server --help` lists; the files they mount exist;
- docker/nginx.conf passes `nginx -t` (Debian's nginx; the replicas' service name replaced by a
  loopback address, since nginx resolves upstream names when it starts);
- the runtime stage's packages exist in apt, and every shared library probe-server and the
  wrappers it opens with dlopen (libprobe_oiio.so, libprobe_render.so) need (readelf NEEDED)
  belongs to one of them or to what they depend on; the image holds both wrappers.

The images themselves were never built here: this is not a substitute for `docker compose up`.
"""
import argparse, os, re, shutil, subprocess, sys, tempfile

import yaml

ap = argparse.ArgumentParser()
ap.add_argument("--bin", required=True)
ap.add_argument("--root", required=True)
args = ap.parse_args()
docker = os.path.join(args.root, "docker")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


help_text = subprocess.run([args.bin, "--help"], capture_output=True, text=True).stdout
known = set(re.findall(r"\[(PROBE_[A-Z0-9_]+)\]", help_text))
check(len(known) > 10, f"--help lists {len(known)} PROBE_* variables")

dockerfile = open(os.path.join(docker, "Dockerfile")).read()
for var in sorted(set(re.findall(r"\b(PROBE_[A-Z0-9_]+)=", dockerfile))):
    check(var in known, f"Dockerfile sets {var}, an option of probe-server")

for name in ("compose.yaml", "compose.replicas.yaml"):
    path = os.path.join(docker, name)
    doc = yaml.safe_load(open(path))
    check(isinstance(doc, dict) and "services" in doc, f"{name} parses, has services")
    for svc, spec in doc.get("services", {}).items():
        env = spec.get("environment", {}) or {}
        items = env.items() if isinstance(env, dict) else (e.split("=", 1) for e in env)
        for key, _ in items:
            if key.startswith("PROBE_"):
                check(key in known, f"{name}: {svc} sets {key}, an option of probe-server")
        for vol in spec.get("volumes", []) or []:
            src = vol.split(":")[0] if isinstance(vol, str) else vol.get("source", "")
            if src.startswith("."):
                check(os.path.exists(os.path.join(docker, src)), f"{name}: {svc} mounts {src}, which exists")
        build = spec.get("build")
        if isinstance(build, dict):
            check(os.path.exists(os.path.join(docker, build.get("context", "."), build.get("dockerfile", "Dockerfile"))),
                  f"{name}: {svc} builds from an existing Dockerfile")

nginx = shutil.which("nginx") or "/usr/sbin/nginx"
if os.path.exists(nginx):
    with tempfile.TemporaryDirectory() as tmp:
        conf = open(os.path.join(docker, "nginx.conf")).read()
        conf = conf.replace("probe-server:8080", "127.0.0.1:9")
        conf = re.sub(r"^pid .*;", f"pid {tmp}/nginx.pid;", conf, flags=re.M)
        conf = re.sub(r"^error_log .*;", f"error_log {tmp}/error.log;", conf, flags=re.M)
        conf = conf.replace("access_log /dev/stdout;", f"access_log {tmp}/access.log;")
        for d in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"):
            os.makedirs(os.path.join(tmp, d))
        conf = conf.replace("http {", "http {\n" + "".join(
            f"  {d}_temp_path {tmp}/{d};\n" for d in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi")), 1)
        if os.geteuid() == 0:
            conf = "user root;\n" + conf
        open(os.path.join(tmp, "nginx.conf"), "w").write(conf)
        r = subprocess.run([nginx, "-t", "-p", tmp, "-c", os.path.join(tmp, "nginx.conf"), "-e", f"{tmp}/error.log"],
                           capture_output=True, text=True)
        check(r.returncode == 0, "docker/nginx.conf passes nginx -t" + ("" if r.returncode == 0 else ": " + r.stderr.strip()))
else:
    print("skip nginx -t: nginx is not installed")

runtime = dockerfile.split("AS runtime", 1)[1]
install = re.search(r"apt-get install[^\n]*((?:\n[^\n]*\\)*\n[^\n]*)", runtime)
pkgs = [p for p in re.findall(r"\b([a-z0-9][a-z0-9.+-]+)\b", install.group(0).split("--no-install-recommends", 1)[1])
        if p not in ("rm", "rf", "var", "lib", "apt", "lists")]
check(len(pkgs) >= 5, f"runtime stage installs {' '.join(pkgs)}")
# The wrappers probe-server opens with dlopen, beside it in the image (where it looks first).
wrappers = ["libprobe_oiio.so", "libprobe_render.so"]
for name in wrappers:
    check(re.search(r"COPY --from=build /src/build/bin/" + re.escape(name) + r" /usr/local/bin/" + re.escape(name), dockerfile) is not None,
          f"the runtime image holds {name} beside probe-server")
# Without package lists (apt-get update never ran, or they were deleted) apt cannot tell.
if "Candidate: (none)" in subprocess.run(["apt-cache", "policy", "libc6"], capture_output=True, text=True).stdout:
    print("skip runtime packages: apt has no package lists here (run apt-get update)")
    print(f"{len(failures)} failure(s)")
    sys.exit(1 if failures else 0)
shown = subprocess.run(["apt-cache", "show", "--no-all-versions"] + pkgs, capture_output=True, text=True)
check(shown.returncode == 0, "apt knows every runtime package" + ("" if shown.returncode == 0 else ": " + shown.stderr.strip()))
deps = subprocess.run(["apt-cache", "depends", "--recurse", "--no-recommends", "--no-suggests", "--no-conflicts",
                       "--no-breaks", "--no-replaces", "--no-enhances"] + pkgs, capture_output=True, text=True).stdout
closure = set(pkgs) | {l.split(":", 1)[1].strip().split(":")[0] for l in deps.splitlines() if "Depends:" in l}
closure |= {l.strip().split(":")[0] for l in deps.splitlines() if l and not l.startswith(" ")}
# probe-server's own NEEDED list, and those of the wrappers it opens with dlopen (beside it in
# the build and in the image): OpenImageIO's and the EGL renderer's.
for binary in [args.bin] + [os.path.join(os.path.dirname(args.bin), w) for w in wrappers]:
    if not os.path.exists(binary):
        check(False, f"{binary} exists")
        continue
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", subprocess.run(["readelf", "-d", binary], capture_output=True, text=True).stdout)
    for lib in needed:
        owner = subprocess.run(["dpkg", "-S", lib], capture_output=True, text=True).stdout
        owners = {l.split(":")[0] for l in owner.splitlines() if l}
        check(bool(owners & closure), f"{os.path.basename(binary)}: {lib} (from {', '.join(sorted(owners)) or '?'}) is in the runtime image")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
