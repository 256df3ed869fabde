// The LRU cache of geometry tables (table_cache.h).
#include "table_cache.h"

#include <list>
#include <mutex>

namespace probe::detail {

namespace {

struct Entry {
    TableKey key;
    std::shared_ptr<const void> table;
    std::size_t bytes;
};

std::mutex cacheMutex;
std::list<Entry> cache;  // most recent first

}  // namespace

std::shared_ptr<const void> findTable(const TableKey& key) {
    std::lock_guard lock(cacheMutex);
    for (auto it = cache.begin(); it != cache.end(); ++it)
        if (it->key == key) {
            cache.splice(cache.begin(), cache, it);
            return cache.front().table;
        }
    return nullptr;
}

void keepTable(const TableKey& key, std::shared_ptr<const void> table, std::size_t bytes) {
    std::lock_guard lock(cacheMutex);
    cache.push_front({key, std::move(table), bytes});
    std::size_t total = 0, count = 0;
    for (auto it = cache.begin(); it != cache.end();) {
        total += it->bytes;
        ++count;
        if (it != cache.begin() && (total > kTableCacheBytes || count > kTableCacheEntries)) {
            total -= it->bytes;
            --count;
            it = cache.erase(it);
        } else {
            ++it;
        }
    }
}

void clearTables() {
    std::lock_guard lock(cacheMutex);
    cache.clear();
}

}  // namespace probe::detail
