// The pool: contexts made once and reused, parallel jobs, texture cache, failures as values.
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "probe/irradiance.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

PreviewRequest simpleRequest(int size) {
    PreviewRequest request;
    request.matrices.r[3][3] = 1.0;
    request.matrices.g[3][3] = 2.0;
    request.matrices.b[2][3] = request.matrices.b[3][2] = 0.5;
    request.size = size;
    return request;
}

std::shared_ptr<const Image> flatEquirect(float value) {
    auto image = std::make_shared<Image>(16, 8);
    std::fill(image->rgb.begin(), image->rgb.end(), value);
    return image;
}

TEST(Renderer, EightParallelRendersReuseTheContexts) {
    std::unique_ptr<Renderer> renderer = Renderer::create(2);
    ASSERT_TRUE(renderer->available()) << renderer->unavailableReason();
    EXPECT_EQ(renderer->stats().contexts, 2);
    for (int round = 0; round < 3; ++round) {
        std::vector<std::future<RenderResult>> futures(8);
        std::vector<std::thread> callers;
        for (int i = 0; i < 8; ++i) {
            callers.emplace_back([&, i] { futures[std::size_t(i)] = renderer->render(simpleRequest(128)); });
        }
        for (std::thread& t : callers) t.join();
        std::set<int> contexts;
        std::vector<std::uint8_t> first;
        for (auto& future : futures) {
            RenderResult r = future.get();
            ASSERT_TRUE(r.ok()) << r.error;
            contexts.insert(r.context);
            if (first.empty()) first = r.png;
            EXPECT_EQ(r.png, first) << "every context draws the same pixels";
        }
        for (int c : contexts) EXPECT_TRUE(c == 0 || c == 1) << c;
    }
    const RendererStats stats = renderer->stats();
    EXPECT_EQ(stats.contexts, 2) << "no context made per request";
    EXPECT_EQ(stats.rendered, 24u);
    EXPECT_EQ(stats.failed, 0u);
    EXPECT_EQ(stats.queued, 0u);
}

TEST(Renderer, BackgroundTextureUploadedOncePerKeyPerContext) {
    RendererOptions options;
    options.threads = 1;
    options.texturesPerContext = 2;
    std::unique_ptr<Renderer> renderer = Renderer::create(options);
    ASSERT_TRUE(renderer->available()) << renderer->unavailableReason();
    auto render = [&](const std::string& key, float value) {
        PreviewRequest request = simpleRequest(16);
        request.background = true;
        request.backgroundEquirect = flatEquirect(value);
        request.backgroundKey = key;
        request.output = Output::LinearFloat;
        RenderResult r = renderer->renderNow(request);
        EXPECT_TRUE(r.ok()) << r.error;
        return r.ok() ? floatPixel(r, 0, 0)[0] : -1.0f;
    };
    EXPECT_FLOAT_EQ(render("a", 1.0f), 1.0f);
    EXPECT_FLOAT_EQ(render("a", 1.0f), 1.0f);
    EXPECT_EQ(renderer->stats().textureUploads, 1u);
    EXPECT_FLOAT_EQ(render("b", 2.0f), 2.0f);
    EXPECT_FLOAT_EQ(render("a", 1.0f), 1.0f);
    EXPECT_EQ(renderer->stats().textureUploads, 2u);
    EXPECT_FLOAT_EQ(render("c", 3.0f), 3.0f);  // evicts b, the least recently used
    EXPECT_FLOAT_EQ(render("a", 1.0f), 1.0f);
    EXPECT_EQ(renderer->stats().textureUploads, 3u);
    EXPECT_FLOAT_EQ(render("b", 2.0f), 2.0f);
    EXPECT_EQ(renderer->stats().textureUploads, 4u);
    EXPECT_FLOAT_EQ(render("", 5.0f), 5.0f);  // no key: uploaded every time
    EXPECT_FLOAT_EQ(render("", 6.0f), 6.0f);
    EXPECT_EQ(renderer->stats().textureUploads, 6u);
}

TEST(Renderer, BothEglPlatformsWorkHereAndAgree) {
    std::vector<std::uint8_t> pngs[2];
    int i = 0;
    for (EglPlatform platform : {EglPlatform::Device, EglPlatform::Surfaceless}) {
        RendererOptions options;
        options.platform = platform;
        options.threads = 1;
        std::unique_ptr<Renderer> renderer = Renderer::create(options);
        ASSERT_TRUE(renderer->available()) << renderer->unavailableReason();
        RenderResult r = renderer->renderNow(simpleRequest(32));
        ASSERT_TRUE(r.ok()) << r.error;
        pngs[i++] = r.png;
    }
    EXPECT_EQ(pngs[0], pngs[1]);
}

TEST(Renderer, UnavailableIsAValueWithAReason) {
    RendererOptions options;
    options.platform = EglPlatform::None;
    std::unique_ptr<Renderer> renderer = Renderer::create(options);
    EXPECT_FALSE(renderer->available());
    EXPECT_NE(renderer->unavailableReason(), "");
    RenderResult r = renderer->renderNow(simpleRequest(16));
    EXPECT_EQ(r.status, RenderStatus::Unavailable);
    EXPECT_NE(r.error, "");
    EXPECT_TRUE(r.png.empty());
}

TEST(Renderer, BadRequestsAreRefusedBeforeQueueing) {
    Renderer& renderer = sharedRenderer();
    ASSERT_TRUE(renderer.available()) << renderer.unavailableReason();
    for (int size : {0, -3, kMaxPreviewSize + 1}) {
        EXPECT_EQ(renderer.renderNow(simpleRequest(size)).status, RenderStatus::BadRequest) << size;
    }
    PreviewRequest noImage = simpleRequest(16);
    noImage.background = true;
    EXPECT_EQ(renderer.renderNow(noImage).status, RenderStatus::BadRequest);
    PreviewRequest nan = simpleRequest(16);
    nan.exposureEv = std::nan("");
    EXPECT_EQ(renderer.renderNow(nan).status, RenderStatus::BadRequest);
    PreviewRequest infinite = simpleRequest(16);
    infinite.matrices.g[1][1] = std::numeric_limits<double>::infinity();
    EXPECT_EQ(renderer.renderNow(infinite).status, RenderStatus::BadRequest);
    PreviewRequest broken = simpleRequest(16);
    broken.background = true;
    auto image = std::make_shared<Image>(16, 8);
    image->rgb.resize(5);
    broken.backgroundEquirect = image;
    EXPECT_EQ(renderer.renderNow(broken).status, RenderStatus::BadRequest);
    EXPECT_TRUE(renderer.renderNow(simpleRequest(1)).ok());
}

TEST(Renderer, FullQueueAnswersOverloaded) {
    RendererOptions options;
    options.threads = 1;
    options.maxQueued = 0;
    std::unique_ptr<Renderer> renderer = Renderer::create(options);
    ASSERT_TRUE(renderer->available()) << renderer->unavailableReason();
    EXPECT_EQ(renderer->renderNow(simpleRequest(16)).status, RenderStatus::Overloaded);
}

TEST(Renderer, RepeatedRendersOfChangingSizes) {
    Renderer& renderer = sharedRenderer();
    for (int size : {256, 17, 1024, 256, 3}) {
        for (Output output : {Output::Png, Output::LinearFloat}) {
            PreviewRequest request = simpleRequest(size);
            request.output = output;
            RenderResult r = renderer.renderNow(request);
            ASSERT_TRUE(r.ok()) << size << ": " << r.error;
            EXPECT_EQ(r.width, size);
            if (output == Output::Png) {
                const Rgba8 image = decodePng(r.png);
                EXPECT_EQ(image.width, size);
                EXPECT_EQ(image.at(size / 2, size / 2)[3], 255);
            } else {
                EXPECT_EQ(r.rgba.size(), std::size_t(size) * std::size_t(size) * 4);
            }
        }
    }
}

TEST(Renderer, StatusNamesAndTonemapNamesRoundTrip) {
    EXPECT_EQ(parseTonemap("none"), Tonemap::None);
    EXPECT_EQ(parseTonemap("aces"), Tonemap::Aces);
    EXPECT_FALSE(parseTonemap("ACES").has_value());
    EXPECT_EQ(tonemapName(Tonemap::Aces), "aces");
    EXPECT_EQ(renderStatusName(RenderStatus::Unavailable), "renderer_unavailable");
}

}  // namespace
}  // namespace probe::render
