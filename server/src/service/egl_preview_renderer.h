// The preview renderer of probe-server: render/'s EGL renderer behind the PreviewRenderer
// hook. Render threads own their GLES contexts for the life of the process.
#pragma once

#include <memory>
#include <string>

#include "service/preview.h"

namespace probe::render {
class Renderer;
class EnvironmentCache;
}  // namespace probe::render

namespace probe::server {

class EglPreviewRenderer final : public PreviewRenderer {
  public:
    // enabled = false: no EGL at all (previews answer 503, /healthz says why).
    EglPreviewRenderer(int threads, bool enabled);
    ~EglPreviewRenderer() override;

    std::string status() const override;
    std::unique_ptr<const PreviewOptions> parseOptions(const KeyValues& query) const override;
    std::string renderPng(const PreviewRequest& request) override;

  private:
    std::unique_ptr<render::Renderer> renderer_;
    std::unique_ptr<render::EnvironmentCache> environments_;
};

}  // namespace probe::server
