#!/usr/bin/env python3
"""Runs the commands of the READMEs as a reader would, and checks what they print.

Usage: readme_commands_test.py SOURCE_DIR BIN_DIR

Every ```sh block of README.md, web/README.md and server/README.md is run (the convention is in
tests/docs/README.md): a real probe-server is started on a free loopback port with its cache in
a temporary folder, the blocks' 127.0.0.1:8080 (in the commands and in what they are expected
to print) is rewritten to that port, and each block runs in bash (set -euo pipefail) from a
temporary copy of the checkout's layout (the source tree's entries linked in, build/bin linked
to BIN_DIR), so that what the commands write lands there and not in the tree. A block passes when it exits 0 and its output (stdout and stderr) contains
the text of each of its `# => TEXT` comments; a block without one fails. Shell variables a
block assigns (NAME=...) are kept for the blocks after it in the same file, as in a reader's
shell. Fences without a language, and shell commands in indented code blocks, fail: they
would be neither run nor marked as illustrations."""
import os, re, shlex, shutil, signal, socket, subprocess, sys, tempfile, time, urllib.request

READMES = ("README.md", "web/README.md", "server/README.md")
BLOCK_TIMEOUT_S = 120
EXPECT = re.compile(r"#\s*=>\s*(.+?)\s*$")
ASSIGNMENT = re.compile(r"^\s*(?:export\s+)?([A-Za-z_][A-Za-z0-9_]*)=")
# A fence as CommonMark reads one: up to 3 spaces, 3 or more backticks, an info string without
# backticks (so inline code such as ```` ```sh ```` in prose is no fence).
FENCE = re.compile(r"^( {0,3})(`{3,})\s*([^`\s]*)[^`]*$")
# Shell commands in an indented (unfenced) code block: unmarked, so untested.
INDENTED_COMMAND = re.compile(r"^ {4,}(\$ |build/bin/|curl |script/|python3 )")

source_dir, bin_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
failures = []


def check(cond, what, detail=""):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        if detail:
            print("     " + detail.replace("\n", "\n     "))
        failures.append(what)


def fenced_blocks(path):
    """(first line, language, text) of each fenced block; unterminated fences fail."""
    blocks, lines = [], open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m.group(1), m.group(2), m.group(3)
        start, body = i + 1, []
        i += 1
        while i < len(lines) and not re.fullmatch(r" {0,3}" + fence + r"`*\s*", lines[i]):
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i])
            i += 1
        if i == len(lines):
            check(False, f"{os.path.relpath(path, source_dir)}:{start}: the fence is closed")
        blocks.append((start, lang, "\n".join(body)))
        i += 1
    return blocks


def unmarked_commands(path):
    """Lines outside fences that look like shell commands in an indented code block."""
    found, inside = [], False
    for n, line in enumerate(open(path, encoding="utf-8").read().split("\n"), 1):
        if FENCE.match(line):
            inside = not inside
        elif not inside and INDENTED_COMMAND.match(line):
            found.append(f"{n}: {line.strip()}")
    return found


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(work):
    """probe-server as script/server starts it, on a free port, its cache under `work`."""
    log = open(os.path.join(work, "probe-server.log"), "w")
    for _ in range(5):
        port = free_port()
        proc = subprocess.Popen(
            [os.path.join(bin_dir, "probe-server"), "--host", "127.0.0.1", "--port", str(port),
             "--cache-dir", os.path.join(work, "var/cache")],
            cwd=work, stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=2) as r:
                    if r.status == 200:
                        return proc, port
            except OSError:
                time.sleep(0.1)
        proc.kill()
        proc.wait()
    return None, None


def reader_checkout(work):
    """A folder laid out like the checkout: the source tree's entries linked in (except build/
    and var/, which are the reader's own), build/bin linked to the binaries under test."""
    for entry in os.listdir(source_dir):
        if entry not in ("build", "var", ".git"):
            os.symlink(os.path.join(source_dir, entry), os.path.join(work, entry))
    os.makedirs(os.path.join(work, "build"))
    os.symlink(bin_dir, os.path.join(work, "build/bin"))


def tree_status():
    """git's view of the source tree (tracked changes and untracked files), or None."""
    try:
        p = subprocess.run(["git", "-C", source_dir, "status", "--porcelain"],
                           capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return set(p.stdout.splitlines()) if p.returncode == 0 else None


def on_port(text, port):
    """The text with the server's documented address replaced by the test server's."""
    return text.replace("127.0.0.1:8080", f"127.0.0.1:{port}").replace(
        "localhost:8080", f"localhost:{port}")


def run_block(work, state, text, port):
    """Runs one block after the variables of the blocks before it; saves those it assigns."""
    script = os.path.join(work, ".block.sh")
    names = sorted({m.group(1) for line in text.split("\n") if (m := ASSIGNMENT.match(line))})
    body = on_port(text, port)
    save = f"declare -p {' '.join(names)} >> {shlex.quote(state)} 2>/dev/null || true" if names else ":"
    with open(script, "w") as f:
        f.write(f"set -euo pipefail\n. {shlex.quote(state)}\ntrap {shlex.quote(save)} EXIT\n{body}\n")
    env = dict(os.environ, PORT=str(port))
    try:
        p = subprocess.run(["bash", script], cwd=work, env=env, capture_output=True, text=True,
                           timeout=BLOCK_TIMEOUT_S)
        return p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired as e:
        out = e.stdout or b""
        return "timeout", out.decode(errors="replace") if isinstance(out, bytes) else out


def run_readme(readme, work, port):
    path = os.path.join(source_dir, readme)
    if not os.path.isfile(path):
        check(False, f"{readme} exists")
        return 0
    blocks = fenced_blocks(path)
    for start, lang, _ in blocks:
        check(lang != "", f"{readme}:{start}: the fence names its language (sh is run, text is not)")
    stray = unmarked_commands(path)
    check(not stray, f"{readme}: no shell command in an unfenced, unmarked code block",
          "\n".join(stray))
    state = os.path.join(work, ".state-" + readme.replace("/", "_"))
    open(state, "w").close()
    ran = 0
    for start, lang, text in blocks:
        if lang != "sh":
            continue
        ran += 1
        name = f"{readme}:{start}"
        expected = [on_port(m.group(1), port) for line in text.split("\n")
                    if (m := EXPECT.search(line))]
        check(bool(expected), f"{name}: the block says what it prints (# => TEXT)")
        status, out = run_block(work, state, text, port)
        shown = f"$ {text.strip()}\n--- output ---\n{out.strip()[-3000:]}"
        check(status == 0, f"{name}: exits 0 (got {status})", shown)
        for e in expected:
            check(e in out, f"{name}: prints {e!r}", shown if status == 0 else "")
    print(f"     {readme}: {ran} sh block(s) run")
    return ran


def main():
    work = tempfile.mkdtemp(prefix="readme-commands-")
    before = tree_status()
    reader_checkout(work)
    server, port = start_server(work)
    check(server is not None, "probe-server answers /healthz on a free port")
    if server is None:
        print(open(os.path.join(work, "probe-server.log")).read()[-3000:])
        sys.exit(1)
    try:
        total = sum(run_readme(r, work, port) for r in READMES)
        check(total > 0, f"some sh blocks were run ({total})")
    finally:
        server.send_signal(signal.SIGTERM)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
    after = tree_status()
    if before is None or after is None:
        print("SKIP the source tree check: " + source_dir + " is not a git checkout")
    else:
        check(after <= before, "the commands wrote nothing into the source tree",
              "\n".join(sorted(after - before)))
    print(f"{len(failures)} failure(s)")
    if not failures:
        shutil.rmtree(work, ignore_errors=True)
    else:
        print("the commands' folder is kept: " + work)
    sys.exit(1 if failures else 0)


main()
