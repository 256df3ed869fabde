#include "service/egl_preview_renderer.h"

#include <cmath>

#include "probe/error.h"
#include "probe/render/probe_preview.h"
#include "probe/render/renderer.h"
#include "service/service.h"

namespace probe::server {

namespace {

// The parameters that change the decoded pixels, hence the background.
std::string decodeKey(const RequestParams& params) {
    std::string key;
    for (const auto& [k, v] : paramsToKeyValues(params))
        if (k == "nonfinite" || k == "negative" || k == "encoding") key += k + "=" + v + "&";
    return key;
}

// render/'s PreviewParams, parsed once per request.
class EglPreviewOptions final : public PreviewOptions {
  public:
    explicit EglPreviewOptions(render::PreviewParams params) : params_(params) {}
    const render::PreviewParams& params() const { return params_; }

    std::string canonical() const override { return render::canonicalPreviewParams(params_); }

    // renderPng's host memory: the RGBA8 readback (size x size x 4 bytes; the float readback
    // is for LinearFloat, which previews never ask for), the PNG, at most about as large, and
    // the std::string copy of it. With background=1 it decodes the probe (counted by the
    // service) and resamples it to 256 x 128 float RGB, which the texture upload copies once
    // more.
    Footprint footprint() const override {
        const std::uint64_t pixels = std::uint64_t(params_.size) * std::uint64_t(params_.size);
        Footprint f;
        f.bufferBytes = 3 * pixels * 4;
        f.decodesImage = params_.background;
        if (params_.background) f.bufferBytes += 2 * std::uint64_t(256) * 128 * 3 * sizeof(float);
        return f;
    }

  private:
    render::PreviewParams params_;
};

}  // namespace

static render::RendererOptions rendererOptions(int threads, bool enabled) {
    render::RendererOptions o;
    o.threads = threads;
    if (!enabled) o.platform = render::EglPlatform::None;
    return o;
}

EglPreviewRenderer::EglPreviewRenderer(int threads, Start when)
    : threads_(threads),
      when_(when),
      environments_(std::make_unique<render::EnvironmentCache>(16)) {
    // Disabled: an unavailable renderer at once, which loads nothing.
    if (when == Start::Never) renderer_ = render::Renderer::create(rendererOptions(threads, false));
}

EglPreviewRenderer::~EglPreviewRenderer() {
    if (starter_.joinable()) starter_.join();
}

void EglPreviewRenderer::start() {
    if (when_ == Start::AfterListening) begin();
}

void EglPreviewRenderer::begin() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (renderer_ || starter_.joinable()) return;  // made, or being made
    starter_ = std::thread([this] {
        std::unique_ptr<render::Renderer> made =
            render::Renderer::create(rendererOptions(threads_, true));
        std::lock_guard<std::mutex> done(mutex_);
        renderer_ = std::move(made);
        made_.notify_all();
    });
}

render::Renderer& EglPreviewRenderer::waitForRenderer() {
    begin();  // on demand, or a preview before start(): made now
    std::unique_lock<std::mutex> lock(mutex_);
    made_.wait(lock, [this] { return renderer_ != nullptr; });
    return *renderer_;
}

std::string EglPreviewRenderer::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!renderer_) return starter_.joinable() ? "starting" : "on demand: not started";
    return renderer_->available() ? "ok" : "unavailable: " + renderer_->unavailableReason();
}

std::unique_ptr<const PreviewOptions> EglPreviewRenderer::parseOptions(
    const KeyValues& query) const {
    return std::make_unique<EglPreviewOptions>(
        render::parsePreviewParams(query));  // throws BadParameter
}

std::string EglPreviewRenderer::renderPng(const PreviewRequest& in) {
    using namespace probe::render;
    const auto* options = dynamic_cast<const EglPreviewOptions*>(&in.options);
    if (!options)
        throw Error(ErrorKind::Internal, "internal",
                    "preview options not made by this renderer's parseOptions");
    const PreviewParams& params = options->params();
    Renderer& renderer = waitForRenderer();
    if (!renderer.available())
        throw ServiceError(ServiceErrorKind::Unavailable, "renderer_unavailable",
                           "no EGL device for previews: " + renderer.unavailableReason() +
                               " (coefficients still work)");
    const Layout layout = in.probe.layout.layout;
    const Frame frame = in.probe.frame;
    const std::string key = backgroundKey(in.id, layout, frame, decodeKey(in.params));
    std::shared_ptr<const Image> environment;
    if (params.background)
        environment = environments_->get(key, [&] {
            return probeEnvironment(in.imageParts, layout, frame, in.params.probe.decode);
        });
    // The matrices, and for exposure=auto the EV that brings them (normalised or not) to the
    // target grey: makePreviewRequest takes both from the ProbeResult.
    const RenderResult r =
        renderer.renderNow(makePreviewRequest(in.probe, params, environment, key));
    switch (r.status) {
        case RenderStatus::Ok:
            return std::string(r.png.begin(), r.png.end());
        case RenderStatus::BadRequest:
            throw Error(ErrorKind::BadParameter, "bad_parameter", r.error);
        case RenderStatus::Unavailable:
            throw ServiceError(ServiceErrorKind::Unavailable, "renderer_unavailable", r.error);
        case RenderStatus::Overloaded:
            throw ServiceError(ServiceErrorKind::Overloaded, "overloaded", r.error);
        case RenderStatus::Failed:
            break;
    }
    throw Error(ErrorKind::Internal, "render_failed", "the preview failed: " + r.error);
}

}  // namespace probe::server
