// The preview renderer of probe-server: render/'s EGL renderer behind the PreviewRenderer
// hook. Render threads own their GLES contexts for the life of the process. The renderer
// (libprobe_render.so, the EGL display, the contexts: ~100 ms and ~60 MiB on llvmpipe) is made
// on a thread of its own from start(), so the server listens and answers without waiting for
// it; /healthz says "starting" until it is made, and a preview asked before then waits for it.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "service/preview.h"

namespace probe::render {
class Renderer;
class EnvironmentCache;
}  // namespace probe::render

namespace probe::server {

class EglPreviewRenderer final : public PreviewRenderer {
  public:
    // enabled = false: no EGL at all (previews answer 503, /healthz says why); nothing is
    // loaded and nothing starts. Otherwise nothing is made until start() or the first preview.
    EglPreviewRenderer(int threads, bool enabled);
    ~EglPreviewRenderer() override;  // waits for a renderer still starting

    void start() override;
    std::string status() const override;
    std::unique_ptr<const PreviewOptions> parseOptions(const KeyValues& query) const override;
    std::string renderPng(const PreviewRequest& request) override;

  private:
    render::Renderer& waitForRenderer();

    const int threads_;
    std::unique_ptr<render::EnvironmentCache> environments_;
    mutable std::mutex mutex_;
    std::condition_variable made_;
    std::unique_ptr<render::Renderer> renderer_;  // set once, under mutex_, then never changed
    std::thread starter_;                         // makes renderer_ (started by start())
};

}  // namespace probe::server
