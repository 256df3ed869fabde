// probe-server: options into a struct, then the service runs until SIGINT or SIGTERM.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "http_server.h"
#include "options.h"

int main(int argc, char** argv) {
    using namespace probe::server;
    const std::vector<std::string> args(argv + 1, argv + argc);
    OptionsOutcome parsed = parseOptions(args, [](const char* name) { return std::getenv(name); });
    if (!parsed.error.empty()) {
        std::cerr << "probe-server: " << parsed.error << "\n";
        return 2;
    }
    if (parsed.help) {
        std::cout << usage();
        return 0;
    }
    return runServer(parsed.options);
}
