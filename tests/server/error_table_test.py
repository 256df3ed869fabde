#!/usr/bin/env python3
"""The status and code table of server/README.md, row by row, against real probe-server
processes: each row is provoked once and its answer must carry that status and that code in a
JSON error body. A row without a way to provoke it here fails the test, and so does a way to
provoke a row the table does not have; `internal` (a bug) is the one row that cannot be
provoked from outside, and it is said so.
Usage: error_table_test.py PROBE_SERVER README"""
import json, re, shutil, signal, socket, struct, sys, tempfile, threading, time

import real_server
from real_server import check, failures

server_bin, readme = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="probe-error-table-")


def table_rows():
    text = open(readme, encoding="utf-8").read()
    block = text.split("<!-- error table:")[1].split("<!-- end of error table -->")[0]
    rows = re.findall(r"^\| (\d{3}) \| `([a-z_]+)` \|", block, re.M)
    return [(int(s), c) for s, c in rows]


def Server(*extra):
    return real_server.Server(server_bin, work, *extra)


def read_response(sock):
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            break
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1]) if lines and len(lines[0].split()) > 1 else 0
    headers = {}
    for line in lines[1:]:
        k, _, v = line.partition(":")
        headers[k.strip().lower()] = v.strip()
    length = int(headers.get("content-length", "0"))
    while len(body) < length:
        chunk = sock.recv(65536)
        if not chunk:
            break
        body += chunk
    return status, headers, body[:length]


def raw(server, data, timeout=30):
    with socket.create_connection(("127.0.0.1", server.port), timeout=timeout) as s:
        s.sendall(data)
        return read_response(s)


def request(server, method, path, body=b"", headers=None):
    h = {"Host": "127.0.0.1", "Connection": "close"}
    if body or method == "POST":
        h["Content-Length"] = str(len(body))
        h.setdefault("Content-Type", "application/octet-stream")
    h.update(headers or {})
    head = f"{method} {path} HTTP/1.1\r\n" + "".join(f"{k}: {v}\r\n" for k, v in h.items()) + "\r\n"
    return raw(server, head.encode("latin-1") + body)


def pfm(w, h, value=lambda i: 0.5, seed=0):
    data = [value(i) + seed * 1e-3 for i in range(w * h * 3)]
    return b"PF\n%d %d\n-1.0\n" % (w, h) + struct.pack("<%df" % len(data), *data)


def code_of(body):
    try:
        return json.loads(body)["error"]["code"]
    except (ValueError, KeyError, TypeError):
        return None


main = Server("--renderer", "none", "--max-upload-mb", "1", "--header-timeout-s", "1",
              "--max-pixels", "1000000")
good = pfm(16, 8)
status, headers, body = request(main, "POST", "/v1/probes", good)
probe_id = json.loads(body)["id"]

token = Server("--renderer", "none", "--api-token", "secret")
busy = Server("--renderer", "none", "--queue", "1", "--debug-compute-delay-ms", "1500")
late = Server("--renderer", "none", "--deadline-s", "1", "--debug-compute-delay-ms", "1500")
capped = Server("--renderer", "none", "--max-connections-per-ip", "1")
budget = Server("--renderer", "none", "--body-budget-mb", "1", "--max-upload-mb", "4")
draining = Server("--renderer", "none", "--drain-timeout-s", "1")
servers = [main, token, busy, late, capped, budget, draining]


def shutting_down():
    # A body still arriving when SIGTERM's drain runs out: 503 and close, not a reset.
    with socket.create_connection(("127.0.0.1", draining.port), timeout=20) as s:
        s.sendall(b"POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: application/octet-stream\r\n"
                  b"Content-Length: 1000\r\n\r\n" + b"x" * 10)
        time.sleep(0.2)
        draining.proc.send_signal(signal.SIGTERM)
        return read_response(s)


def overloaded():
    # One computation holds the one place of the queue; a second upload meanwhile is refused.
    t = threading.Thread(target=lambda: request(busy, "POST", "/v1/probes", pfm(16, 8, seed=1)))
    t.start()
    time.sleep(0.5)
    answer = request(busy, "POST", "/v1/probes", pfm(16, 8, seed=2))
    t.join()
    return answer


def too_many_connections():
    with socket.create_connection(("127.0.0.1", capped.port)) as held:
        held.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        read_response(held)  # kept alive: the address holds its one connection
        return request(capped, "GET", "/healthz")


def body_budget():
    # A 2 MiB body half sent holds the 1 MiB budget; another body meanwhile is refused.
    with socket.create_connection(("127.0.0.1", budget.port)) as big:
        big.sendall(b"POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: application/octet-stream\r\n"
                    b"Content-Length: 2097152\r\n\r\n" + b"x" * (1 << 20))
        time.sleep(0.3)
        return request(budget, "POST", "/v1/probes", pfm(16, 8, seed=3))


def request_timeout():
    with socket.create_connection(("127.0.0.1", main.port), timeout=10) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")  # the headers never end
        return read_response(s)


def multipart(fields):
    boundary = "probe-boundary"
    body = b"".join(b"--%s\r\nContent-Disposition: form-data; name=\"%s\"; filename=\"%s.pfm\"\r\n"
                    b"Content-Type: application/octet-stream\r\n\r\n%s\r\n" %
                    (boundary.encode(), n.encode(), n.encode(), d) for n, d in fields)
    body += b"--%s--\r\n" % boundary.encode()
    return request(main, "POST", "/v1/probes", body,
                   {"Content-Type": f"multipart/form-data; boundary={boundary}"})


bomb = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n" + bytes(4096)
nan = pfm(16, 8, value=lambda i: float("nan") if i == 5 else 0.5)
provoke = {
    (400, "bad_parameter"): lambda: request(main, "POST", "/v1/probes?order=9", good),
    (400, "unknown_parameter"): lambda: request(main, "GET", f"/v1/probes/{probe_id}?fram=paper"),
    (400, "invalid_id"): lambda: request(main, "GET", "/v1/probes/not-an-id"),
    (400, "empty_body"): lambda: request(main, "POST", "/v1/probes", b""),
    (400, "missing_field"): lambda: multipart([("px", good)]),
    (400, "bad_request"): lambda: raw(main, b"GET /healthz HTTP/1.1\r\nHost: x\r\nNo colon here\r\n\r\n"),
    (401, "unauthorized"): lambda: request(token, "POST", "/v1/probes", good),
    (404, "probe_not_found"): lambda: request(main, "GET", "/v1/probes/" + "0" * 64),
    (404, "not_found"): lambda: request(main, "GET", "/no/such/file.txt"),
    (405, "method_not_allowed"): lambda: request(main, "DELETE", f"/v1/probes/{probe_id}"),
    (408, "request_timeout"): request_timeout,
    (413, "too_many_pixels"): lambda: request(main, "POST", "/v1/probes", bomb),
    (413, "payload_too_large"): lambda: request(main, "POST", "/v1/probes", b"x" * (2 << 20)),
    (414, "uri_too_long"): lambda: request(main, "GET", "/healthz?" + "a" * 9000),
    (415, "unsupported_media"): lambda: request(main, "POST", "/v1/probes", b"not an image, really"),
    (415, "unsupported_media_type"): lambda: request(main, "POST", "/v1/probes", good,
                                                     {"Content-Type": "text/plain"}),
    (422, "corrupt_image"): lambda: request(main, "POST", "/v1/probes", good[:200]),
    (422, "non_finite_pixels"): lambda: request(main, "POST", "/v1/probes", nan),
    (422, "wrong_shape"): lambda: request(main, "POST", "/v1/probes", pfm(10, 7)),
    (429, "overloaded"): overloaded,
    (431, "request_header_fields_too_large"): lambda: request(main, "GET", "/healthz", headers={"X-Big": "y" * 9000}),
    (501, "not_implemented"): lambda: raw(main, b"POST /v1/probes HTTP/1.1\r\nHost: x\r\n"
                                          b"Transfer-Encoding: gzip, chunked\r\n\r\n0\r\n\r\n"),
    (505, "http_version_not_supported"): lambda: raw(main, b"GET /healthz HTTP/2.0\r\nHost: x\r\n\r\n"),
    (503, "shutting_down"): shutting_down,
    (503, "renderer_unavailable"): lambda: request(main, "GET", f"/v1/probes/{probe_id}/preview.png"),
    (503, "busy"): body_budget,
    (503, "too_many_connections"): too_many_connections,
    (504, "deadline_exceeded"): lambda: request(late, "POST", "/v1/probes", pfm(16, 8, seed=4)),
}
not_from_outside = {(500, "internal"): "a bug: no request is meant to reach it"}

try:
    rows = table_rows()
    check(len(rows) >= 20, f"server/README.md's error table has {len(rows)} rows")
    check(len(set(rows)) == len(rows), "each status and code appears once in the table")
    for row in rows:
        if row in not_from_outside:
            print(f"not provoked: {row[0]} {row[1]} ({not_from_outside[row]})")
            continue
        if row not in provoke:
            check(False, f"{row[0]} {row[1]}: the test has no way to provoke it")
            continue
        status, headers, body = provoke[row]()
        code = code_of(body)
        check(status == row[0] and code == row[1],
              f"{row[0]} {row[1]}: answered {status} {code} ({body[:120]!r})")
        check(headers.get("content-type", "").startswith("application/json"),
              f"{row[0]} {row[1]}: a JSON body")
        if row[0] in (429, 503) and row[1] != "renderer_unavailable":
            check(headers.get("retry-after") == "1", f"{row[0]} {row[1]}: Retry-After: 1")
        if row[0] == 405:
            check("allow" in headers, "405: with Allow")
    for row in provoke:
        check(row in rows, f"{row[0]} {row[1]}, provoked here, is a row of the table")
finally:
    for s in servers:
        s.stop()
    shutil.rmtree(work, ignore_errors=True)

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print(f"every row of the table answered as it says ({len(rows)} rows)")
