#include "transport/connection.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace probe::server {
namespace {

using Clock = RequestLimiter::Clock;

// Milliseconds from now until `deadline`, at most `cap`; 0 when it passed.
int millisUntil(Clock::time_point deadline, std::chrono::milliseconds cap) {
    const auto now = Clock::now();
    if (deadline <= now) return 0;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    return static_cast<int>(std::max<std::int64_t>(1, std::min(left, cap).count()));
}

// poll() for one event, retried on EINTR; true when it came.
bool waitFor(int fd, short events, int ms) {
    pollfd p{fd, events, 0};
    int n;
    do n = ::poll(&p, 1, ms);
    while (n < 0 && errno == EINTR);
    return n > 0;
}

void addressOf(const sockaddr_storage& addr, std::string& ip, int& port) {
    char text[INET6_ADDRSTRLEN] = "";
    if (addr.ss_family == AF_INET) {
        const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
        inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
        port = ntohs(a->sin_port);
    } else if (addr.ss_family == AF_INET6) {
        const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
        inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
        port = ntohs(a->sin6_port);
    }
    ip = text;
}

}  // namespace

ssize_t Connection::read(char* ptr, size_t size) {
    if (!limiter_.mayRead()) return -1;
    if (next_ == end_) {
        const ssize_t n = receive(buffer_, sizeof buffer_, limiter_.deadline());
        if (n <= 0) return n;
        next_ = buffer_;
        end_ = buffer_ + n;
    }
    const size_t n = std::min<size_t>(size, static_cast<size_t>(end_ - next_));
    std::memcpy(ptr, next_, n);
    limiter_.consumed(next_, n);
    next_ += n;
    return static_cast<ssize_t>(n);
}

SocketConnection::SocketConnection(int fd, const RequestLimits& limits,
                                   std::chrono::milliseconds readTimeout,
                                   std::chrono::milliseconds writeTimeout)
    : Connection(limits), fd_(fd), readTimeout_(readTimeout), writeTimeout_(writeTimeout) {}

SocketConnection::~SocketConnection() {
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
}

bool SocketConnection::is_readable() const {
    return hasBufferedInput() || waitFor(fd_, POLLIN, static_cast<int>(readTimeout_.count()));
}

bool SocketConnection::is_writable() const {
    return waitFor(fd_, POLLOUT, static_cast<int>(writeTimeout_.count()));
}

ssize_t SocketConnection::receive(char* ptr, size_t size, Clock::time_point deadline) {
    // Each wait ends at the per-read timeout or the phase's deadline, whichever comes first.
    const int ms = millisUntil(deadline, readTimeout_);
    if (ms == 0 || !waitFor(fd_, POLLIN, ms)) {
        limiter().timedOut();
        return -1;
    }
    ssize_t n;
    do n = ::recv(fd_, ptr, size, 0);
    while (n < 0 && errno == EINTR);
    return n;
}

ssize_t SocketConnection::write(const char* ptr, size_t size) {
    if (!is_writable()) return -1;
    ssize_t n;
    do n = ::send(fd_, ptr, size, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    return n;
}

void SocketConnection::get_remote_ip_and_port(std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) addressOf(addr, ip, port);
}

void SocketConnection::get_local_ip_and_port(std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) addressOf(addr, ip, port);
}

Connection::Next SocketConnection::waitForRequest(std::chrono::milliseconds idle) {
    if (hasBufferedInput()) return Next::Request;
    if (!waitFor(fd_, POLLIN, static_cast<int>(idle.count()))) return Next::Silent;
    char probe;
    ssize_t n;
    do n = ::recv(fd_, &probe, 1, MSG_PEEK);
    while (n < 0 && errno == EINTR);
    return n > 0 ? Next::Request : Next::Closed;
}

ssize_t MemoryConnection::receive(char* ptr, size_t size, Clock::time_point) {
    const size_t n = std::min(size, input_.size());
    std::memcpy(ptr, input_.data(), n);
    input_.remove_prefix(n);
    return static_cast<ssize_t>(n);
}

ssize_t MemoryConnection::write(const char* ptr, size_t size) {
    output_.append(ptr, size);
    return static_cast<ssize_t>(size);
}

void MemoryConnection::get_remote_ip_and_port(std::string& ip, int& port) const {
    ip = "127.0.0.1";
    port = 1;
}

void MemoryConnection::get_local_ip_and_port(std::string& ip, int& port) const {
    ip = "127.0.0.1";
    port = 2;
}

Connection::Next MemoryConnection::waitForRequest(std::chrono::milliseconds) {
    return hasBufferedInput() || !input_.empty() ? Next::Request : Next::Closed;
}

bool serveRequest(Connection& connection, unsigned maxRequests,
                  const std::function<bool(bool last)>& serveOne,
                  const std::function<std::string(ReadRefusal)>& answerRefusal) {
    RequestLimiter& limiter = connection.limiter();
    limiter.beginRequest(Clock::now());
    const bool keepOpen = serveOne(++connection.served_ >= maxRequests);
    if (limiter.refusal() != ReadRefusal::None) {
        // httplib gives up on a request line it could not read without answering.
        if (limiter.inRequestLine()) {
            const std::string reply = answerRefusal(limiter.refusal());
            connection.write(reply.data(), reply.size());
        }
        return false;  // what follows on the connection is the rest of a refused request
    }
    return keepOpen && connection.served_ < maxRequests;
}

}  // namespace probe::server
