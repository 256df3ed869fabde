#include "transport/connection_caps.h"

namespace probe::server {

ReadRefusal ConnectionCaps::admit(const std::string& key) {
    if (open_ >= maxConnections_) return ReadRefusal::TooManyConnections;
    if (!key.empty()) {
        std::size_t& n = perAddress_[key];
        if (n >= maxPerAddress_) {
            if (n == 0) perAddress_.erase(key);
            return ReadRefusal::TooManyFromAddress;
        }
        ++n;
    }
    ++open_;
    return ReadRefusal::None;
}

ReadRefusal ConnectionCaps::move(std::string& key, const std::string& to) {
    if (key == to) return ReadRefusal::None;
    if (!to.empty()) {
        std::size_t& n = perAddress_[to];
        if (n >= maxPerAddress_) {
            if (n == 0) perAddress_.erase(to);
            return ReadRefusal::TooManyFromAddress;
        }
        ++n;
    }
    if (!key.empty()) {
        auto it = perAddress_.find(key);
        if (it != perAddress_.end() && --it->second == 0) perAddress_.erase(it);
    }
    key = to;
    return ReadRefusal::None;
}

void ConnectionCaps::release(const std::string& key) {
    if (open_ > 0) --open_;
    if (key.empty()) return;
    auto it = perAddress_.find(key);
    if (it != perAddress_.end() && --it->second == 0) perAddress_.erase(it);
}

std::size_t ConnectionCaps::fromAddress(const std::string& key) const {
    auto it = perAddress_.find(key);
    return it == perAddress_.end() ? 0 : it->second;
}

}  // namespace probe::server
