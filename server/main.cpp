// probe-server: options into a struct, then the service runs until SIGINT or SIGTERM.
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "service/egl_preview_renderer.h"
#include "server.h"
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
    const ServerOptions& o = parsed.options;
    // A cache file over RLIMIT_FSIZE must fail its write (EFBIG: counted, served from compute),
    // not kill the server with SIGXFSZ's default action.
    std::signal(SIGXFSZ, SIG_IGN);
    blockStopSignals();  // before the render threads start: SIGTERM must reach runServer
    // Created once, destroyed before main returns (its destructor joins the render threads).
    const auto when = o.renderer == "egl"         ? EglPreviewRenderer::Start::AfterListening
                      : o.renderer == "on-demand" ? EglPreviewRenderer::Start::OnFirstPreview
                                                  : EglPreviewRenderer::Start::Never;
    EglPreviewRenderer renderer(int(o.renderThreads), when);
    return runServer(o, &renderer);
}
