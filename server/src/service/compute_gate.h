// Admission control for computations: at most `maxPending` running or waiting (beyond that
// the caller is told to come back later: HTTP 429), at most `concurrency` running at once.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>

namespace probe::server {

class ComputeGate {
public:
    ComputeGate(std::size_t maxPending, std::size_t concurrency)
        : maxPending_(maxPending), concurrency_(concurrency ? concurrency : 1) {}

    // Held while computing; releases the slot when destroyed.
    class Ticket {
    public:
        explicit Ticket(ComputeGate* gate) : gate_(gate) {}
        Ticket(Ticket&& other) noexcept : gate_(other.gate_) { other.gate_ = nullptr; }
        Ticket(const Ticket&) = delete;
        Ticket& operator=(const Ticket&) = delete;
        Ticket& operator=(Ticket&&) = delete;
        ~Ticket() {
            if (gate_) gate_->release();
        }

    private:
        ComputeGate* gate_;
    };

    // nullopt when the queue is full; otherwise blocks until a slot runs.
    std::optional<Ticket> enter() {
        std::unique_lock lock(mutex_);
        if (pending_ >= maxPending_) return std::nullopt;
        ++pending_;
        ready_.wait(lock, [&] { return running_ < concurrency_; });
        ++running_;
        return std::optional<Ticket>(std::in_place, this);
    }

    std::size_t pending() const {
        std::lock_guard lock(mutex_);
        return pending_;
    }
    std::size_t running() const {
        std::lock_guard lock(mutex_);
        return running_;
    }

private:
    void release() {
        {
            std::lock_guard lock(mutex_);
            --running_;
            --pending_;
        }
        ready_.notify_one();
    }

    const std::size_t maxPending_, concurrency_;
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::size_t pending_ = 0, running_ = 0;
};

}  // namespace probe::server
