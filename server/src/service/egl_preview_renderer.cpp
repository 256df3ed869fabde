#include "service/egl_preview_renderer.h"

#include <array>
#include <cmath>

#include "probe/error.h"
#include "probe/render/probe_preview.h"
#include "probe/render/renderer.h"
#include "service/service.h"

namespace probe::server {

namespace {

std::array<double, 16> matrix(const nlohmann::json& doc, const char* channel) {
    return doc.at("matrices").at(channel).get<std::array<double, 16>>();
}

// The parameters that change the decoded pixels, hence the background.
std::string decodeKey(const RequestParams& params) {
    std::string key;
    for (const auto& [k, v] : paramsToKeyValues(params))
        if (k == "nonfinite" || k == "negative" || k == "encoding") key += k + "=" + v + "&";
    return key;
}

}  // namespace

static render::RendererOptions rendererOptions(int threads, bool enabled) {
    render::RendererOptions o;
    o.threads = threads;
    if (!enabled) o.platform = render::EglPlatform::None;
    return o;
}

EglPreviewRenderer::EglPreviewRenderer(int threads, bool enabled)
    : renderer_(render::Renderer::create(rendererOptions(threads, enabled))),
      environments_(std::make_unique<render::EnvironmentCache>(16)) {}

EglPreviewRenderer::~EglPreviewRenderer() = default;

std::string EglPreviewRenderer::status() const {
    return renderer_->available() ? "ok" : "unavailable: " + renderer_->unavailableReason();
}

std::string EglPreviewRenderer::canonicalOptions(const KeyValues& query) const {
    return render::canonicalPreviewParams(render::parsePreviewParams(query));
}

// renderPng's host memory: the RGBA8 readback (size x size x 4 bytes; the float readback is
// for LinearFloat, which previews never ask for), the PNG, at most about as large, and the
// std::string copy of it. With background=1 it decodes the probe (counted by the service) and
// resamples it to 256 x 128 float RGB, which the texture upload copies once more.
PreviewRenderer::Footprint EglPreviewRenderer::footprint(const KeyValues& query) const {
    const render::PreviewParams params = render::parsePreviewParams(query);
    const std::uint64_t pixels = std::uint64_t(params.size) * std::uint64_t(params.size);
    Footprint f;
    f.bufferBytes = 3 * pixels * 4;
    f.decodesImage = params.background;
    if (params.background) f.bufferBytes += 2 * std::uint64_t(256) * 128 * 3 * sizeof(float);
    return f;
}

std::string EglPreviewRenderer::renderPng(const PreviewRequest& in) {
    using namespace probe::render;
    const PreviewParams params = parsePreviewParams(in.query);  // throws BadParameter
    if (!renderer_->available())
        throw ServiceError(ServiceErrorKind::Unavailable, "renderer_unavailable",
                           "no EGL device for previews: " + renderer_->unavailableReason() +
                               " (coefficients still work)");
    const nlohmann::json& doc = in.document;
    const Layout layout = *parseLayout(doc.at("layout").get<std::string>());
    const Frame frame = *parseFrame(doc.at("frame").get<std::string>());
    const auto& exposure = doc.at("exposure");
    // The EV that brings these (possibly normalised) matrices to the target grey.
    const double autoEv = exposure.at("ev").get<double>() -
                          std::log2(exposure.at("normalization_scale").get<double>());
    const std::string key =
        backgroundKey(doc.at("id").get<std::string>(), layout, frame, decodeKey(in.params));
    std::shared_ptr<const Image> environment;
    if (params.background)
        environment = environments_->get(key, [&] {
            return probeEnvironment(in.imageParts, layout, frame, in.params.probe.decode);
        });
    const RenderResult r = renderer_->renderNow(makePreviewRequest(
        matricesFromColumnMajor(matrix(doc, "r"), matrix(doc, "g"), matrix(doc, "b")), autoEv,
        params, environment, key));
    switch (r.status) {
        case RenderStatus::Ok: return std::string(r.png.begin(), r.png.end());
        case RenderStatus::BadRequest: throw Error(ErrorKind::BadParameter, "bad_parameter", r.error);
        case RenderStatus::Unavailable:
            throw ServiceError(ServiceErrorKind::Unavailable, "renderer_unavailable", r.error);
        case RenderStatus::Overloaded:
            throw ServiceError(ServiceErrorKind::Overloaded, "overloaded", r.error);
        case RenderStatus::Failed: break;
    }
    throw Error(ErrorKind::Internal, "render_failed", "the preview failed: " + r.error);
}

}  // namespace probe::server
