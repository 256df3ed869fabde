// Coalesces concurrent identical work: while a computation for a key runs, later callers with
// the same key wait for its outcome (value or exception) instead of computing again. Nothing
// is remembered once it finished: the cache is the memory, and a failure is not kept.
#pragma once

#include <functional>
#include <future>
#include <mutex>
#include <string>
#include <unordered_map>

namespace probe::server {

template <class T>
class InFlight {
public:
    struct Outcome {
        T value;
        bool leader;  // true for the caller that ran `compute`
    };

    // Rethrows what `compute` threw, to every caller that waited for it.
    Outcome run(const std::string& key, const std::function<T()>& compute) {
        std::promise<T> promise;
        {
            std::unique_lock lock(mutex_);
            if (auto it = running_.find(key); it != running_.end()) {
                std::shared_future<T> future = it->second;
                lock.unlock();
                return {future.get(), false};
            }
            running_.emplace(key, promise.get_future().share());
        }
        try {
            T value = compute();
            finish(key);
            promise.set_value(value);
            return {std::move(value), true};
        } catch (...) {
            finish(key);
            promise.set_exception(std::current_exception());
            throw;
        }
    }

    std::size_t running() const {
        std::lock_guard lock(mutex_);
        return running_.size();
    }

private:
    void finish(const std::string& key) {
        std::lock_guard lock(mutex_);
        running_.erase(key);
    }

    mutable std::mutex mutex_;
    std::unordered_map<std::string, std::shared_future<T>> running_;
};

}  // namespace probe::server
