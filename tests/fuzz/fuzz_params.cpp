// Parameter parsing: a query-string-like text split into key=value pairs; any input is
// either accepted (and then canonicalises to something that parses to the same result) or
// refused with probe::Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include "probe/error.h"
#include "probe/params.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    probe::KeyValues kv;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t end = std::min(text.find('&', start), text.size());
        const std::string pair = text.substr(start, end - start);
        const std::size_t eq = pair.find('=');
        kv.emplace_back(pair.substr(0, eq), eq == std::string::npos ? "" : pair.substr(eq + 1));
        start = end + 1;
    }
    try {
        const probe::RequestParams p = probe::parseParams(kv);
        const probe::RequestParams again = probe::parseParams(probe::paramsToKeyValues(p));
        if (probe::canonicalParams(p) != probe::canonicalParams(again)) __builtin_trap();
    } catch (const probe::Error&) {
    }
    return 0;
}
