#include "transport/idle_connections.h"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <vector>

namespace probe::server {

IdleConnections::IdleConnections(std::chrono::milliseconds idle, Resume resume)
    : idle_(idle), resume_(std::move(resume)) {
    epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
    wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = wake_;
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, wake_, &ev);
    thread_ = std::thread([this] { loop(); });
}

IdleConnections::~IdleConnections() {
    stop();
    ::close(wake_);
    ::close(epoll_);
}

void IdleConnections::park(std::unique_ptr<SocketConnection> connection) {
    if (stopping_) return;  // closed here, by the unique_ptr
    // A next request already read into the connection's buffer never wakes epoll.
    if (connection->hasBufferedInput()) {
        resume_(std::move(connection));
        return;
    }
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    const int fd = connection->socket();
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP | EPOLLONESHOT;
    ev.data.fd = fd;
    if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &ev) != 0) return;  // closed
    parked_[fd] = Parked{std::move(connection), std::chrono::steady_clock::now()};
}

void IdleConnections::stop() {
    {
        std::lock_guard lock(mutex_);
        if (stopping_) return;
        stopping_ = true;
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_, &one, sizeof one);
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(mutex_);
    parked_.clear();
}

std::size_t IdleConnections::size() const {
    std::lock_guard lock(mutex_);
    return parked_.size();
}

void IdleConnections::loop() {
    std::vector<epoll_event> events(64);
    auto lastSweep = std::chrono::steady_clock::now();
    while (!stopping_) {
        // Wakes at least every 100 ms to close the connections silent for too long.
        const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 100);
        if (stopping_) break;
        std::vector<std::unique_ptr<SocketConnection>> ready;
        {
            std::lock_guard lock(mutex_);
            for (int i = 0; i < n; ++i) {
                auto it = parked_.find(events[i].data.fd);
                if (it == parked_.end()) continue;  // the eventfd
                ::epoll_ctl(epoll_, EPOLL_CTL_DEL, it->first, nullptr);
                ready.push_back(std::move(it->second.connection));
                parked_.erase(it);
            }
            const auto now = std::chrono::steady_clock::now();
            if (now - lastSweep >= std::chrono::milliseconds(100)) {
                closeExpired(now);
                lastSweep = now;
            }
        }
        // Readable (a request, or the client closing: the worker finds out which).
        for (auto& c : ready) resume_(std::move(c));
    }
}

void IdleConnections::closeExpired(std::chrono::steady_clock::time_point now) {
    for (auto it = parked_.begin(); it != parked_.end();) {
        if (now - it->second.since < idle_) {
            ++it;
            continue;
        }
        ::epoll_ctl(epoll_, EPOLL_CTL_DEL, it->first, nullptr);
        it = parked_.erase(it);  // closes it
    }
}

}  // namespace probe::server
