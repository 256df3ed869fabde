// A store's health as events: each change (writes failing, writes working again, a remote store
// unreachable, reachable again) is told once to a listener, the server's log, not once per
// request. The store calls report() after every outcome; only a change reaches the listener.
#pragma once

#include <functional>
#include <mutex>
#include <string>

namespace probe::server {

class StateChanges {
  public:
    // ok: the store works again; else `why` failed (e.g. "No space left on device").
    using Listener = std::function<void(bool ok, const std::string& why)>;

    // A store that is failing already (a remote store down at start) is told at once.
    void setListener(Listener listener) {
        std::lock_guard lock(mutex_);
        listener_ = std::move(listener);
        if (!ok_ && listener_) listener_(false, why_);
    }
    // The outcome of one write or round trip. Starts out ok.
    void report(bool ok, const std::string& why = {}) {
        std::lock_guard lock(mutex_);
        if (ok == ok_) return;
        ok_ = ok;
        why_ = why;
        if (listener_) listener_(ok, why);
    }

  private:
    std::mutex mutex_;
    Listener listener_;
    bool ok_ = true;
    std::string why_;
};

}  // namespace probe::server
