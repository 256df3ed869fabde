#include "raw_http.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cerrno>

namespace probe::test {

RawReply readUntilClosed(int fd, std::chrono::milliseconds limit) {
    using Clock = std::chrono::steady_clock;
    RawReply out;
    const auto start = Clock::now();
    const auto end = start + limit;
    char buf[16384];
    while (Clock::now() < end) {
        pollfd p{fd, POLLIN, 0};
        const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
        if (::poll(&p, 1, std::max(int(ms.count()), 1)) <= 0) continue;
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n > 0) {
            out.bytes.append(buf, std::size_t(n));
            continue;
        }
        if (n == 0) out.closed = true;
        if (n < 0 && errno == ECONNRESET) out.reset = true;
        if (n < 0 && errno == EINTR) continue;
        break;
    }
    out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
}

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

}  // namespace

std::vector<RawResponse> splitResponses(const std::string& bytes) {
    std::vector<RawResponse> out;
    std::size_t at = 0;
    while (at < bytes.size()) {
        const std::size_t headEnd = bytes.find("\r\n\r\n", at);
        if (headEnd == std::string::npos) break;
        RawResponse r;
        r.head = bytes.substr(at, headEnd - at);
        if (r.head.rfind("HTTP/1.1 ", 0) != 0 || r.head.size() < 12) break;
        r.status = std::atoi(r.head.substr(9, 3).c_str());
        const std::string h = lower(r.head);
        r.connectionClose = h.find("\r\nconnection: close") != std::string::npos;
        std::size_t length = 0;
        if (const std::size_t cl = h.find("\r\ncontent-length:"); cl != std::string::npos)
            length = std::size_t(std::atoll(h.c_str() + cl + 17));
        const std::size_t bodyAt = headEnd + 4;
        if (bytes.size() < bodyAt + length) break;
        r.body = bytes.substr(bodyAt, length);
        out.push_back(std::move(r));
        at = bodyAt + length;
    }
    return out;
}

}  // namespace probe::test
