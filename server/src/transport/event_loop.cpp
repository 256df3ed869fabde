#include "transport/event_loop.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

namespace probe::server {
namespace {

constexpr std::chrono::milliseconds kSweep{50};  // how often deadlines are checked
constexpr int kReadsPerWakeup = 16;              // then other connections get their turn
constexpr std::size_t kMaxDraining = 1024;       // refused connections read out at once
constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
// After the drain timeout: how long the 503s may take to go out before run() returns.
constexpr std::chrono::milliseconds kExitGrace{1000};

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

EventLoop::EventLoop(EventLoopConfig config, Dispatch dispatch, RequestHandler handle,
                     RefusalAnswer answer)
    : config_(std::move(config)),
      dispatch_(std::move(dispatch)),
      handle_(std::move(handle)),
      answer_(std::move(answer)),
      budget_(config_.bodyBudgetBytes),
      pool_(64 * 1024, config_.bufferPoolBytes),
      caps_(config_.maxConnections, config_.maxConnectionsPerAddress) {
    epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
    wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = wake_;
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, wake_, &ev);
}

EventLoop::~EventLoop() {
    connections_.clear();
    resumed_.clear();
    ::close(wake_);
    ::close(epoll_);
}

void EventLoop::stop() {
    {
        std::lock_guard lock(resumeMutex_);
        stopping_ = true;
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_, &one, sizeof one);
}

void EventLoop::shutdown(std::chrono::milliseconds timeout) {
    {
        std::lock_guard lock(resumeMutex_);
        drainTimeout_ = timeout;
        shutdownRequested_ = true;
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_, &one, sizeof one);
}

TransportStats EventLoop::stats() const {
    return {openCount_.load(), sendingCount_.load(), budget_.used(), budget_.limit(),
            config_.maxConnections};
}

void EventLoop::run(Listener& listener) {
    listener_ = &listener;
    listen_ = listener.fd();
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = listen_;
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, listen_, &ev);
    std::vector<epoll_event> events(256);
    auto lastSweep = Clock::now();
    while (!stopping_) {
        const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()),
                                   static_cast<int>(kSweep.count()));
        const auto now = Clock::now();
        bool acceptable = false;
        for (int i = 0; i < n && !stopping_; ++i) {
            const int fd = events[i].data.fd;
            if (fd == listen_) {
                acceptable = true;
                continue;
            }
            if (fd == wake_) {
                std::uint64_t count;
                [[maybe_unused]] ssize_t r = ::read(wake_, &count, sizeof count);
                continue;
            }
            auto it = connections_.find(fd);
            if (it == connections_.end()) continue;
            Connection& c = *it->second;
            switch (c.state) {
                case Connection::State::Receiving:
                    readFrom(c, now);
                    break;
                case Connection::State::Sending:
                    writeTo(c, now);
                    break;
                case Connection::State::Draining:
                    drain(c, now);
                    break;
                case Connection::State::Working:
                case Connection::State::Parked:
                    break;
            }
        }
        takeResumed(now);
        // New connections after the closes of this round, which make room under the caps.
        if (acceptable && !stopping_ && !shuttingDown_) acceptAll(now);
        if (shutdownRequested_ && !shuttingDown_) beginShutdown(now);
        if (shuttingDown_ && !drainExpired_ && now >= drainDeadline_) expireShutdown(now);
        if (now - lastSweep >= kSweep) {
            sweep(now);
            lastSweep = now;
        }
        if (shuttingDown_ && drained(now)) break;
    }
    {
        // Workers that finish from now on close their connections themselves.
        std::lock_guard lock(resumeMutex_);
        stopping_ = true;
    }
    if (listen_ >= 0) ::epoll_ctl(epoll_, EPOLL_CTL_DEL, listen_, nullptr);
    connections_.clear();
}

bool EventLoop::drained(Clock::time_point now) const {
    if (drainExpired_) return now >= exitDeadline_ || connections_.empty();
    return connections_.empty() && working_.empty();
}

void EventLoop::beginShutdown(Clock::time_point now) {
    shuttingDown_ = true;
    {
        std::lock_guard lock(resumeMutex_);
        drainDeadline_ = now + drainTimeout_;
    }
    // New connections are refused from now on (a load balancer moves on at once).
    ::epoll_ctl(epoll_, EPOLL_CTL_DEL, listen_, nullptr);
    listener_->close();
    listen_ = -1;
    std::vector<int> fds;
    for (const auto& [fd, c] : connections_) fds.push_back(fd);
    for (int fd : fds) {
        auto it = connections_.find(fd);
        if (it == connections_.end()) continue;
        Connection& c = *it->second;
        switch (c.state) {
            case Connection::State::Receiving:
                // A request whose bytes are here but not read yet is under way too.
                if (!c.receiver().hasBytes()) readFrom(c, now);
                it = connections_.find(fd);
                if (it != connections_.end() && it->second->state == Connection::State::Receiving &&
                    !it->second->receiver().hasBytes())
                    close(fd);  // idle between requests
                break;
            case Connection::State::Sending:
                c.closeAfter = true;
                break;
            case Connection::State::Parked:
                refuse(c, ReadRefusal::ShuttingDown, now);
                break;
            case Connection::State::Draining:
            case Connection::State::Working:
                break;
        }
    }
    parked_.clear();
}

void EventLoop::expireShutdown(Clock::time_point now) {
    drainExpired_ = true;
    exitDeadline_ = now + std::min(config_.linger, kExitGrace);
    const std::string answer = answer_(ReadRefusal::ShuttingDown);
    {
        // Answered while no worker can give its connection back (and so free it).
        std::lock_guard lock(resumeMutex_);
        for (auto& [fd, c] : working_) c->answerInstead(answer.data(), answer.size());
    }
    std::vector<int> receiving;
    for (const auto& [fd, c] : connections_)
        if (c->state == Connection::State::Receiving) receiving.push_back(fd);
    for (int fd : receiving) {
        auto it = connections_.find(fd);
        if (it == connections_.end()) continue;
        if (it->second->receiver().hasBytes())
            refuse(*it->second, ReadRefusal::ShuttingDown, now);  // still arriving: 503
        else
            close(fd);
    }
}

void EventLoop::acceptAll(Clock::time_point now) {
    for (;;) {
        sockaddr_storage addr{};
        socklen_t len = sizeof addr;
        const int fd = ::accept4(listen_, reinterpret_cast<sockaddr*>(&addr), &len,
                                 SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
            if (errno == EMFILE || errno == ENFILE) {
                // Out of descriptors: stop accepting for a moment instead of spinning on a
                // listening socket that stays readable.
                epoll_event ev{};
                ev.data.fd = listen_;
                ::epoll_ctl(epoll_, EPOLL_CTL_MOD, listen_, &ev);
                acceptPaused_ = true;
                acceptResume_ = now + std::chrono::milliseconds(100);
            }
            return;  // EAGAIN: all taken; ECONNABORTED and the like: the client left
        }
        int on = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
        std::string ip;
        int port = 0;
        addressOf(addr, ip, port);
        auto c = std::make_unique<Connection>(fd, ip, port, config_.limits, budget_, pool_);
        c->since = now;
        Connection& ref = *c;
        connections_[fd] = std::move(c);
        // Behind a trusted proxy the peer is the proxy: the address cap waits for a request.
        const std::string key = config_.trustProxy ? std::string() : ip;
        const ReadRefusal capped = caps_.admit(key);
        if (capped == ReadRefusal::TooManyFromAddress && park(ref, key, now)) continue;
        if (capped != ReadRefusal::None) {
            refuse(ref, capped, now);
            continue;
        }
        ref.counted = true;
        ref.addressKey = config_.trustProxy ? std::string() : ip;
        openCount_ = caps_.open();
        watch(ref, EPOLLIN | EPOLLRDHUP);
    }
}

bool EventLoop::park(Connection& c, const std::string& key, Clock::time_point now) {
    // No more waiting than there are connections of `key` with a worker that could make room
    // (so that parking holds no more descriptors than the cap already allows).
    std::size_t working = 0, parked = 0;
    for (const auto& [fd, w] : working_) working += w->addressKey == key;
    for (int fd : parked_) {
        auto it = connections_.find(fd);
        parked += it != connections_.end() && it->second->addressKey == key;
    }
    if (parked >= working) return false;
    c.state = Connection::State::Parked;
    c.addressKey = key;
    c.since = now + config_.linger;  // refused then at the latest
    parked_.push_back(c.fd());
    return true;
}

bool EventLoop::workingFrom(const std::string& key) const {
    for (const auto& [fd, c] : working_)
        if (c->addressKey == key) return true;
    return false;
}

void EventLoop::reviewParked(const std::string& key, Clock::time_point now) {
    if (parked_.empty() || key.empty()) return;
    const std::vector<int> fds = parked_;
    for (int fd : fds) {
        auto it = connections_.find(fd);
        if (it == connections_.end() || it->second->state != Connection::State::Parked ||
            it->second->addressKey != key)
            continue;
        Connection& c = *it->second;
        const ReadRefusal capped = caps_.admit(key);
        if (capped == ReadRefusal::TooManyFromAddress && workingFrom(key)) return;  // wait on
        std::erase(parked_, fd);
        c.state = Connection::State::Receiving;
        c.since = now;
        if (capped != ReadRefusal::None) {
            refuse(c, capped, now);
            continue;
        }
        c.counted = true;
        openCount_ = caps_.open();
        watch(c, EPOLLIN | EPOLLRDHUP);
        readFrom(c, now);  // what it sent while it waited
    }
}

void EventLoop::watch(Connection& c, std::uint32_t events) {
    if (c.registered && c.events == events) return;
    epoll_event ev{};
    ev.events = events;
    ev.data.fd = c.fd();
    if (::epoll_ctl(epoll_, c.registered ? EPOLL_CTL_MOD : EPOLL_CTL_ADD, c.fd(), &ev) == 0) {
        c.registered = true;
        c.events = events;
    }
}

void EventLoop::close(int fd) {
    auto it = connections_.find(fd);
    if (it == connections_.end()) return;
    Connection& c = *it->second;
    if (c.registered) ::epoll_ctl(epoll_, EPOLL_CTL_DEL, fd, nullptr);
    if (c.counted) caps_.release(c.addressKey);
    if (c.state == Connection::State::Draining) --draining_;
    if (c.state == Connection::State::Parked) std::erase(parked_, fd);
    const std::string key = c.counted ? c.addressKey : std::string();
    openCount_ = caps_.open();
    connections_.erase(it);  // closes the socket
    reviewParked(key, Clock::now());  // room under the cap
}

void EventLoop::readFrom(Connection& c, Clock::time_point now) {
    RequestReceiver& r = c.receiver();
    for (int i = 0; i < kReadsPerWakeup; ++i) {
        const std::span<char> room = r.space();
        if (room.empty()) break;
        ssize_t n;
        do n = ::recv(c.fd(), room.data(), room.size(), 0);
        while (n < 0 && errno == EINTR);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
            close(c.fd());  // the client left (mid-request: nothing to answer)
            return;
        }
        if (n < 0) break;  // all read for now
        r.received(static_cast<std::size_t>(n), now);
        if (r.state() == RequestReceiver::State::Body ||
            r.state() == RequestReceiver::State::Complete) {
            // Behind a trusted proxy, the request's client counts from its headers on.
            if (config_.trustProxy && c.counted && c.addressKey != r.forwardedFor()) {
                if (const ReadRefusal capped = caps_.move(c.addressKey, r.forwardedFor());
                    capped != ReadRefusal::None)
                    r.refuse(capped);
            }
        }
        if (r.wantsContinue() && r.state() == RequestReceiver::State::Body) {
            r.takeContinue();
            if (!c.writeInterim(kContinue.data(), kContinue.size())) {
                close(c.fd());
                return;
            }
        }
        if (r.state() == RequestReceiver::State::Complete ||
            r.state() == RequestReceiver::State::Refused)
            break;
    }
    switch (r.state()) {
        case RequestReceiver::State::Complete:
            toWorker(c);
            return;
        case RequestReceiver::State::Refused:
            refuse(c, r.refusal(), now);
            return;
        default:
            break;
    }
    if (c.hasPendingOutput()) writeTo(c, now);  // a 100 Continue the socket did not take
}

void EventLoop::toWorker(Connection& c) {
    const int fd = c.fd();
    if (c.registered) ::epoll_ctl(epoll_, EPOLL_CTL_DEL, fd, nullptr);
    c.registered = false;
    c.state = Connection::State::Working;
    auto it = connections_.find(fd);
    Connection* raw = it->second.release();
    connections_.erase(it);
    working_[fd] = raw;
    raw->newResponse();
    ++raw->served;
    dispatch_([this, raw] {
        std::unique_ptr<Connection> owned(raw);
        RequestReceiver& r = owned->receiver();
        ReceivedRequest request;
        request.bytes = r.request();
        request.headerSize = r.headerSize();
        request.chunked = r.chunked();
        request.bodySha256 = r.bodySha256();
        request.bodyHashMs = r.bodyHashMs();
        request.remoteIp = owned->peerIp();
        request.remotePort = owned->peerPort();
        request.headersAt = r.headersAt();
        request.draining = &shutdownRequested_;
        request.last = owned->served >= config_.keepAliveRequests || r.lastOfConnection() ||
                       shutdownRequested_;
        const bool more = handle_(request, *owned);
        owned->closeAfter = !more || request.last;
        std::unique_lock lock(resumeMutex_);
        if (stopping_) return;  // closed here
        resumed_.push_back(std::move(owned));
        lock.unlock();
        const std::uint64_t one = 1;
        [[maybe_unused]] ssize_t n = ::write(wake_, &one, sizeof one);
    });
}

void EventLoop::takeResumed(Clock::time_point now) {
    std::vector<std::unique_ptr<Connection>> back;
    {
        std::lock_guard lock(resumeMutex_);
        back.swap(resumed_);
    }
    for (auto& c : back) resumed(std::move(c), now);
}

void EventLoop::resumed(std::unique_ptr<Connection> owned, Clock::time_point now) {
    const int fd = owned->fd();
    Connection& c = *owned;
    working_.erase(fd);
    connections_[fd] = std::move(owned);
    if (shuttingDown_) c.closeAfter = true;
    // The body is answered: its budget and buffer go back now, not when the output is sent.
    if (!c.closeAfter) c.receiver().next(now);
    c.state = Connection::State::Sending;
    c.since = now;
    const std::string key = c.addressKey;
    writeTo(c, now);  // may close it (and so review the parked connections)
    if (connections_.count(fd)) reviewParked(key, now);  // kept open: a parked one may wait in vain
}

void EventLoop::writeTo(Connection& c, Clock::time_point now) {
    switch (c.flush()) {
        case Connection::Flush::Failed:
            close(c.fd());
            return;
        case Connection::Flush::Blocked:
            if (c.state == Connection::State::Sending) {
                watch(c, EPOLLOUT);
                c.since = now;  // progress, or just started
            } else {
                watch(c, EPOLLIN | EPOLLOUT | EPOLLRDHUP);
            }
            return;
        case Connection::Flush::Done:
            break;
    }
    if (c.state == Connection::State::Draining) {
        c.shutdownWrite();
        watch(c, EPOLLIN | EPOLLRDHUP);
        return;
    }
    if (c.state != Connection::State::Sending) {
        watch(c, EPOLLIN | EPOLLRDHUP);
        return;
    }
    if (c.closeAfter) {
        close(c.fd());
        return;
    }
    afterResponse(c, now);
}

void EventLoop::afterResponse(Connection& c, Clock::time_point now) {
    RequestReceiver& r = c.receiver();
    c.state = Connection::State::Receiving;
    c.since = now;
    switch (r.state()) {
        case RequestReceiver::State::Complete:
            toWorker(c);
            return;  // pipelined
        case RequestReceiver::State::Refused:
            refuse(c, r.refusal(), now);
            return;
        default:
            watch(c, EPOLLIN | EPOLLRDHUP);
    }
}

void EventLoop::refuse(Connection& c, ReadRefusal why, Clock::time_point now) {
    const std::string answer = answer_(why);
    // The client may still be sending what the answer refuses (a body over the limit, a
    // request on a connection past a cap): it is read and dropped for a moment (nginx's
    // lingering close), so that the client reads the answer instead of a reset. A client that
    // is still sending its headers (414, 431, 408) is closed at once: its bytes are the attack.
    // A request refused for its framing (400, 501, 505) is read out too: what follows it is
    // never served, and the client reads the answer rather than a reset.
    const bool linger = why == ReadRefusal::BodyTooLarge || why == ReadRefusal::BodyBudget ||
                        why == ReadRefusal::TooManyConnections ||
                        why == ReadRefusal::TooManyFromAddress ||
                        why == ReadRefusal::ShuttingDown || why == ReadRefusal::Malformed ||
                        why == ReadRefusal::UnsupportedCoding ||
                        why == ReadRefusal::VersionNotSupported;
    if (!c.write(answer.data(), answer.size()) || !linger || draining_ >= kMaxDraining) {
        // 408 and the like: written if the socket takes it now, else the client is just closed.
        close(c.fd());
        return;
    }
    c.state = Connection::State::Draining;
    ++draining_;
    c.since = now + config_.linger;
    writeTo(c, now);
}

void EventLoop::drain(Connection& c, Clock::time_point now) {
    if (c.hasPendingOutput()) {
        const int fd = c.fd();
        writeTo(c, now);
        if (connections_.find(fd) == connections_.end()) return;
    }
    char scratch[16 * 1024];
    for (int i = 0; i < kReadsPerWakeup; ++i) {
        const ssize_t n = ::recv(c.fd(), scratch, sizeof scratch, 0);
        if (n > 0) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
        close(c.fd());  // the client closed: the answer was read
        return;
    }
}

void EventLoop::sweep(Clock::time_point now) {
    if (acceptPaused_ && now >= acceptResume_ && listen_ >= 0) {
        epoll_event ev{};
        ev.events = EPOLLIN;
        ev.data.fd = listen_;
        ::epoll_ctl(epoll_, EPOLL_CTL_MOD, listen_, &ev);
        acceptPaused_ = false;
    }
    std::vector<int> expired;
    std::vector<int> late;
    std::vector<int> parkedTooLong;
    std::size_t sending = 0;
    for (auto& [fd, c] : connections_) {
        switch (c->state) {
            case Connection::State::Receiving:
                if (!c->receiver().hasBytes()) {
                    if (now - c->since >= config_.keepAliveIdle) expired.push_back(fd);
                } else if (c->receiver().expire(now)) {
                    late.push_back(fd);
                }
                break;
            case Connection::State::Sending:
                ++sending;
                if (now - c->since >= config_.writeTimeout) {
                    c->abort();  // what the kernel still holds for it is dropped too
                    expired.push_back(fd);
                }
                break;
            case Connection::State::Draining:
                if (now >= c->since) expired.push_back(fd);
                break;
            case Connection::State::Parked:
                if (now >= c->since) parkedTooLong.push_back(fd);
                break;
            case Connection::State::Working:
                break;
        }
    }
    sendingCount_ = sending;
    for (int fd : expired) close(fd);
    for (int fd : parkedTooLong) {
        auto it = connections_.find(fd);
        if (it == connections_.end() || it->second->state != Connection::State::Parked) continue;
        std::erase(parked_, fd);
        it->second->state = Connection::State::Receiving;
        refuse(*it->second, ReadRefusal::TooManyFromAddress, now);
    }
    for (int fd : late) {
        auto it = connections_.find(fd);
        if (it != connections_.end()) refuse(*it->second, ReadRefusal::Timeout, now);
    }
}

}  // namespace probe::server
