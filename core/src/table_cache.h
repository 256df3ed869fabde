// Internal to core: the process's small LRU cache of geometry tables that depend only on a
// layout and a size (never on pixels): the projection's tables (projection_tables.h), the error
// model's brute-force geometry of its copy, the sun reference's texel geometry. At most
// kTableCacheEntries entries and kTableCacheBytes bytes stay (the most recent one always): a
// request keeps up to four (its tables, its copy's, the copy's geometry, the sun's), so the
// tables of six probe sizes stay warm.
#pragma once

#include <cstddef>
#include <memory>

namespace probe::detail {

constexpr std::size_t kTableCacheBytes = std::size_t(1) << 30;
constexpr std::size_t kTableCacheEntries = 24;

// What a table is of. `kind` tells the tables apart (TableKind); the rest its parameters.
struct TableKey {
    int kind, a, b, rule, order, precision;
    bool operator==(const TableKey&) const = default;
};

enum TableKind : int {
    kEquirectTables = 0,
    kQuadrantTables = 1,   // + the layout
    kCopyGeometry = 100,   // + the layout
    kTexelGeometry = 200,  // + the layout
};

// The table of `key`, or nullptr; a found one becomes the most recent.
std::shared_ptr<const void> findTable(const TableKey& key);
// Keeps `table` of `bytes` as the most recent, dropping the least recent beyond the limits.
void keepTable(const TableKey& key, std::shared_ptr<const void> table, std::size_t bytes);
// Drops every table (benchmarks measure cold and warm calls).
void clearTables();

// The table of `key`, built by build() (outside the lock: two builders may race, both right)
// when it is not kept. T has bytes().
template <class T, class Build>
std::shared_ptr<const T> cachedTable(const TableKey& key, Build build) {
    if (std::shared_ptr<const void> found = findTable(key))
        return std::static_pointer_cast<const T>(found);
    std::shared_ptr<const T> table = build();
    keepTable(key, table, table->bytes());
    return table;
}

}  // namespace probe::detail
