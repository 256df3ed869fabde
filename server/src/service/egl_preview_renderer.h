// The preview renderer of probe-server: render/'s EGL renderer behind the PreviewRenderer
// hook. Render threads own their GLES contexts for the life of the process. The renderer
// (libprobe_render.so, the EGL display, the contexts: ~120 ms and ~70 MiB on llvmpipe) is made
// on a thread of its own from start(), so the server listens and answers without waiting for
// it; /healthz says "starting" until it is made, and a preview asked before then waits for it.
// On demand it is made by the first preview instead.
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
    enum class Start {
        AfterListening,  // --renderer egl: made in the background from start()
        OnFirstPreview,  // --renderer on-demand: made by the first preview, which waits for it
                         // (idle memory without Mesa; /healthz says "on demand: not started")
        Never,           // --renderer none: no EGL at all, nothing loaded (previews answer 503)
    };
    // Nothing is made here (Never: an unavailable renderer that loads nothing).
    EglPreviewRenderer(int threads, Start when);
    ~EglPreviewRenderer() override;  // waits for a renderer still starting

    void start() override;
    std::string status() const override;
    std::unique_ptr<const PreviewOptions> parseOptions(const KeyValues& query) const override;
    std::string renderPng(const PreviewRequest& request) override;

  private:
    void begin();  // starts making the renderer on starter_, once
    render::Renderer& waitForRenderer();

    const int threads_;
    const Start when_;
    std::unique_ptr<render::EnvironmentCache> environments_;
    mutable std::mutex mutex_;
    std::condition_variable made_;
    std::unique_ptr<render::Renderer> renderer_;  // set once, under mutex_, then never changed
    std::thread starter_;                         // makes renderer_ (begun by begin())
};

}  // namespace probe::server
