// parseOptions with a given environment instead of the process's: shared by the option tests
// and the Redis backend's.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "options.h"

namespace probe::server::test_support {

inline OptionsOutcome parse(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
    return parseOptions(args, [env](const char* name) -> const char* {
        auto it = env.find(name);
        return it == env.end() ? nullptr : it->second.c_str();
    });
}

}  // namespace probe::server::test_support
