#include "transport/connection.h"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

namespace probe::server {
namespace {

// send() without waiting; bytes taken, or -1 when the client is gone.
ssize_t sendSome(int fd, const char* data, std::size_t size) {
    ssize_t n;
    do n = ::send(fd, data, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    while (n < 0 && errno == EINTR);
    if (n >= 0) return n;
    return errno == EAGAIN || errno == EWOULDBLOCK ? 0 : -1;
}

}  // namespace

Connection::Connection(int fd, std::string peerIp, int peerPort, const RequestLimits& limits,
                       BodyBudget& budget, BufferPool& pool)
    : fd_(fd), peerIp_(std::move(peerIp)), peerPort_(peerPort), receiver_(limits, budget, pool) {}

Connection::~Connection() {
    if (!aborted_) ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
}

bool Connection::write(const char* data, std::size_t size) {
    int expected = kNobody;
    if (!responder_.compare_exchange_strong(expected, kWorker) && expected != kWorker)
        return false;  // the event loop answered instead
    receiver_.releaseBody();  // the handler is done with the body: a response is being written
    return queue(data, size);
}

bool Connection::answerInstead(const char* data, std::size_t size) {
    int expected = kNobody;
    if (!responder_.compare_exchange_strong(expected, kEventLoop)) return false;
    while (size > 0) {  // what the socket takes now; the client is closed soon after
        const ssize_t n = sendSome(fd_, data, size);
        if (n <= 0) break;
        data += n;
        size -= static_cast<std::size_t>(n);
    }
    ::shutdown(fd_, SHUT_WR);
    return true;
}

bool Connection::writeInterim(const char* data, std::size_t size) { return queue(data, size); }

bool Connection::queue(const char* data, std::size_t size) {
    if (failed_) return false;
    if (!hasPendingOutput()) {
        pending_.clear();
        sent_ = 0;
        while (size > 0) {
            const ssize_t n = sendSome(fd_, data, size);
            if (n < 0) {
                failed_ = true;
                return false;
            }
            if (n == 0) break;
            data += n;
            size -= static_cast<std::size_t>(n);
        }
    }
    pending_.append(data, size);
    return true;
}

Connection::Flush Connection::flush() {
    while (hasPendingOutput()) {
        const ssize_t n = sendSome(fd_, pending_.data() + sent_, pending_.size() - sent_);
        if (n < 0) {
            failed_ = true;
            return Flush::Failed;
        }
        if (n == 0) return Flush::Blocked;
        sent_ += static_cast<std::size_t>(n);
    }
    pending_.clear();
    pending_.shrink_to_fit();
    sent_ = 0;
    return Flush::Done;
}

void Connection::shutdownWrite() { ::shutdown(fd_, SHUT_WR); }

void Connection::abort() {
    const linger reset{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
    aborted_ = true;
}

}  // namespace probe::server
