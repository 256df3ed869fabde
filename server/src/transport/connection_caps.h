// How many connections the server holds, in all (--max-connections, sized to the descriptor
// limit by default) and per client address (--max-connections-per-ip). Behind a proxy
// (--trust-proxy) the address is the one X-Forwarded-For names, known only once a request's
// headers are in; until then the connection counts in the total only. Keys are plain
// strings; an empty key is counted in the total only. Used by the event loop's thread alone.
#pragma once

#include <cstddef>
#include <string>
#include <unordered_map>

#include "transport/request_limits.h"

namespace probe::server {

class ConnectionCaps {
  public:
    ConnectionCaps(std::size_t maxConnections, std::size_t maxPerAddress)
        : maxConnections_(maxConnections), maxPerAddress_(maxPerAddress) {}

    // A new connection under `key`: None (then it is counted), or why it is refused.
    ReadRefusal admit(const std::string& key);
    // A counted connection moves from `key` to `to` (a request named its client); key becomes
    // `to`. None, or TooManyFromAddress (then it still counts under the old key).
    ReadRefusal move(std::string& key, const std::string& to);
    // A counted connection under `key` closed.
    void release(const std::string& key);

    std::size_t open() const { return open_; }
    std::size_t fromAddress(const std::string& key) const;
    std::size_t maxConnections() const { return maxConnections_; }

  private:
    const std::size_t maxConnections_, maxPerAddress_;
    std::size_t open_ = 0;
    std::unordered_map<std::string, std::size_t> perAddress_;
};

}  // namespace probe::server
