// core/model_choice.h and model=auto in the pipeline: the reference against the
// full-resolution brute force (worst channel, relative to its mean) on synthetic probes (every
// layout; sizes the block size does not divide) and real ones; the maximum stable in the number of
// normals; the choice on a band-limited order-1 probe (order 1), the synthetic sky (order 2, never
// the sun) and the sky + sun (the sun); the chosen answer equal to the fixed request of that order
// and sun; no candidate within E; rooitou_park at E = 0.05 takes the sun; probes without a dominant
// light never do.
#include "probe/model_choice.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "probe/irradiance.h"
#include "probe/probe.h"
#include "quadrature.h"
#include "reference.h"
#include "sky_and_sun.h"

namespace probe {
namespace {

// max_c max_n |a_c(n) - b_c(n)| / mean_n b_c(n): the figure the reference is held to.
double worstChannelDifference(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    glm::dvec3 mean(0.0), worst(0.0);
    for (const glm::dvec3& e : b) mean += e / double(b.size());
    for (std::size_t i = 0; i < a.size(); ++i) worst = glm::max(worst, glm::abs(a[i] - b[i]));
    return std::max({worst.x / mean.x, worst.y / mean.y, worst.z / mean.z});
}

double referenceAgainstBruteForce(const Image& image, Layout layout, int normals) {
    const std::vector<glm::dvec3> n = detail::fibonacciSphere(normals);
    return worstChannelDifference(IrradianceReference(image, layout).at(n),
                                  bruteForceIrradiance(image, layout, n));
}

Image skyAndSun(Layout layout, int w, int h) {
    Image image = probe_test::renderSky(layout, w, h);
    probe_test::addSun(image, layout, probe_test::standardSun());
    return image;
}

ProbeOptions autoModel(double maxError, Layout layout) {
    ProbeOptions o;
    o.layout = layout;
    o.autoModel = true;
    o.maxError = maxError;
    return o;
}

const ModelCandidate& chosen(const ProbeResult& r) {
    return r.model->candidates[std::size_t(r.model->chosen)];
}

// The answer of model=auto is the answer of the fixed request of its choice.
void expectSameAnswer(const ProbeResult& a, const ProbeResult& fixed) {
    EXPECT_EQ(a.order, fixed.order);
    ASSERT_EQ(a.radiance.L.size(), fixed.radiance.L.size());
    for (std::size_t k = 0; k < a.radiance.L.size(); ++k)
        EXPECT_EQ(a.radiance.L[k], fixed.radiance.L[k]);
    EXPECT_EQ(a.matrices.r, fixed.matrices.r);
    EXPECT_EQ(a.matrices.b, fixed.matrices.b);
    EXPECT_EQ(a.sun.has_value(), fixed.sun.has_value());
    if (a.sun && fixed.sun) {
        EXPECT_EQ(a.sun->sun->direction, fixed.sun->sun->direction);
        EXPECT_EQ(a.sun->sun->irradiance, fixed.sun->sun->irradiance);
        EXPECT_EQ(a.sun->residualMatrices.g, fixed.sun->residualMatrices.g);
    }
    EXPECT_EQ(a.stats.irradianceError.byOrder[2].max, fixed.stats.irradianceError.byOrder[2].max);
    EXPECT_FALSE(fixed.model.has_value());
}

ProbeResult fixedRequest(const Image& image, ProbeOptions o, const ModelCandidate& c) {
    o.autoModel = false;
    o.order = c.order;
    o.sun = c.sun;
    return analyzeImage(image, o);
}

TEST(IrradianceReference, WithinTheBoundOfTheFullResolutionBruteForceOnSyntheticProbes) {
    struct Shape {
        Layout layout;
        int w, h;
    };
    for (const Shape c : {Shape{Layout::Equirect, 512, 256}, Shape{Layout::Angular, 256, 256},
                         Shape{Layout::MirrorBall, 301, 301}, Shape{Layout::Equirect, 300, 150},
                         Shape{Layout::Strip, 384, 64}, Shape{Layout::Cross, 256, 192}}) {
        const Image sky = probe_test::renderSky(c.layout, c.w, c.h);
        const Image sunny = skyAndSun(c.layout, c.w, c.h);
        const double skyErr = referenceAgainstBruteForce(sky, c.layout, 256);
        const double sunErr = referenceAgainstBruteForce(sunny, c.layout, 256);
        std::printf(
            "%s %dx%d: reference vs full-resolution brute force %.2e (sky), %.2e (sky + sun)\n",
            layoutName(c.layout).data(), c.w, c.h, skyErr, sunErr);
        EXPECT_LE(skyErr, kReferenceBound) << layoutName(c.layout);
        EXPECT_LE(sunErr, kReferenceBound) << layoutName(c.layout);
    }
}

TEST(IrradianceReference, WithinTheBoundOfTheFullResolutionBruteForceOnRealProbes) {
    const std::string dir = probe_test::sharedProbesDir();
    if (dir.empty()) GTEST_SKIP() << "../shared/probes is absent: real probes not checked";
    const std::vector<std::string> files = {"polyhaven/rooitou_park_1k.hdr",
                                            "polyhaven/venice_sunset_1k.hdr",
                                            "polyhaven/kiara_1_dawn_1k.hdr",
                                            "polyhaven/immenstadter_horn_1k.hdr",
                                            "polyhaven/studio_small_03_1k.hdr",
                                            "polyhaven/st_fagans_interior_1k.hdr",
                                            "polyhaven/dikhololo_night_1k.hdr",
                                            "probulator/uffizi.hdr",
                                            "probulator/grace.hdr",
                                            "debevec/grace_strip.exr",
                                            "debevec/grace_probe_250.exr",
                                            "synthetic/spot1Lux.hdr"};
    for (const std::string& file : files) {
        const Decoded d = decodeImage(probe_test::readFileBytes(dir + "/" + file), {});
        const Layout layout = chooseLayout(std::nullopt, d.image.width, d.image.height).layout;
        const double err = referenceAgainstBruteForce(d.image, layout, 128);
        const IrradianceReference ref(d.image, layout);
        std::printf(
            "%s: reference %dx%d blocks of %d, %d cut: %.2e of the "
            "full-resolution brute force\n",
            file.c_str(), ref.blocksAcross(), ref.blocksDown(), ref.factor(), ref.splitBlocks(),
            err);
        EXPECT_LE(err, kReferenceBound) << file;
    }
}

// The reported error against the one computed from the full-resolution brute force at the
// same normals: the reference's bound carries over to the figure behind the choice.
TEST(ModelChoice, ReportedErrorWithinTheBoundOfTheFullResolutionFigure) {
    const Image image = skyAndSun(Layout::Equirect, 512, 256);
    ProbeOptions o = autoModel(0.05, Layout::Equirect);
    o.frame = Frame::Paper;
    const ProbeResult r = analyzeImage(image, o);
    ASSERT_TRUE(r.model.has_value());
    const std::vector<glm::dvec3>& n = modelErrorNormals();
    const std::vector<glm::dvec3> full = bruteForceIrradiance(image, Layout::Equirect, n);
    const ProbeResult one = fixedRequest(image, o, r.model->candidates[0]);
    const ProbeResult sun = fixedRequest(image, o, r.model->candidates[2]);
    const double e1 = channelError(full, n, [&](glm::dvec3 d) {
                          return evaluateIrradiance(one.radiance, d);
                      }).worst;
    const double e2 = channelError(full, n, [&](glm::dvec3 d) {
                          return evaluateIrradiance(sun.radiance, d);
                      }).worst;
    ASSERT_TRUE(sun.sun && sun.sun->sun);
    const Sun& s = *sun.sun->sun;
    const double es =
        channelError(full, n, [&](glm::dvec3 d) {
            return sunModelIrradiance(sun.sun->residual, s.direction, s.irradiance, d);
        }).worst;
    std::printf(
        "sky + sun: order 1 %.5f (brute force %.5f), order 2 %.5f (%.5f), sun %.5f (%.5f)\n",
        r.model->candidates[0].error.worst, e1, r.model->candidates[1].error.worst, e2,
        r.model->candidates[2].error.worst, es);
    EXPECT_NEAR(r.model->candidates[0].error.worst, e1, kReferenceBound);
    EXPECT_NEAR(r.model->candidates[1].error.worst, e2, kReferenceBound);
    EXPECT_NEAR(r.model->candidates[2].error.worst, es, kReferenceBound);
}

// The same on a real probe of the repository (web/probes, 256x128, CC0): every candidate's
// reported error against the full-resolution brute force at the same 4096 normals.
TEST(ModelChoice, ReportedErrorWithinTheBoundOnTheGalleryProbe) {
    const auto bytes =
        probe_test::readFileBytes(std::string(PROBE_SOURCE_DIR) + "/web/probes/rooitou_park.hdr");
    ProbeOptions o;
    o.autoModel = true;
    o.frame = Frame::Paper;
    const ProbeResult r = analyzeProbe(bytes, o);
    ASSERT_TRUE(r.model.has_value());
    const Image image = decodeImage(bytes, {}).image;
    const std::vector<glm::dvec3>& n = modelErrorNormals();
    const std::vector<glm::dvec3> full = bruteForceIrradiance(image, Layout::Equirect, n);
    for (const ModelCandidate& c : r.model->candidates) {
        ASSERT_TRUE(c.available);
        const ProbeResult fixed = fixedRequest(image, o, c);
        const double e =
            channelError(full, n, [&](glm::dvec3 d) {
                if (!c.sun) return evaluateIrradiance(fixed.radiance, d);
                const Sun& s = *fixed.sun->sun;
                return sunModelIrradiance(fixed.sun->residual, s.direction, s.irradiance, d);
            }).worst;
        std::printf(
            "rooitou_park 256x128, order %d%s: reported %.5f, full-resolution brute force %.5f\n",
            c.order, c.sun ? " + sun" : "", c.error.worst, e);
        EXPECT_NEAR(c.error.worst, e, kReferenceBound);
    }
}

TEST(ModelChoice, SkyAndSunTakesTheSun) {
    const Image image = skyAndSun(Layout::Equirect, 512, 256);
    const ProbeResult r = analyzeImage(image, autoModel(0.05, Layout::Equirect));
    ASSERT_TRUE(r.model.has_value());
    ASSERT_EQ(r.model->candidates.size(), 3u);
    EXPECT_GT(r.model->candidates[1].error.worst, 0.05);
    EXPECT_TRUE(r.model->met);
    EXPECT_EQ(chosen(r).order, 2);
    EXPECT_TRUE(chosen(r).sun);
    EXPECT_LE(chosen(r).error.worst, 0.05);
    expectSameAnswer(r, fixedRequest(image, autoModel(0.05, Layout::Equirect), chosen(r)));
}

TEST(ModelChoice, BandLimitedOrderOneProbeTakesOrderOne) {
    const std::vector<glm::dvec3> c = {
        {3.0, 3.2, 3.6}, {0.8, 0.9, 1.2}, {0.1, 0.05, 0.0}, {0.3, 0.15, 0.05}};
    const Image image =
        probe_test::renderEnvironment(Layout::Equirect, 256, 128, probe_test::bandLimited(c), 2);
    const ProbeResult r = analyzeImage(image, autoModel(0.01, Layout::Equirect));
    ASSERT_TRUE(r.model.has_value());
    std::printf("band-limited order 1: order 1 %.2e, order 2 %.2e\n",
                r.model->candidates[0].error.worst, r.model->candidates[1].error.worst);
    EXPECT_EQ(chosen(r).order, 1);
    EXPECT_FALSE(chosen(r).sun);
    EXPECT_LT(chosen(r).error.worst, 2 * kReferenceBound);
    EXPECT_EQ(r.order, 1);
    EXPECT_EQ(r.radiance.L.size(), 4u);
    expectSameAnswer(r, fixedRequest(image, autoModel(0.01, Layout::Equirect), chosen(r)));
}

// The synthetic sky has no sun: order 2 meets a small E, order 1 does not; with an E nothing
// meets, the most accurate available candidate is chosen and the sun is never one.
TEST(ModelChoice, SkyWithoutADominantLightNeverTakesTheSun) {
    const Image sky = probe_test::renderSky(Layout::Equirect, 512, 256);
    for (double E : {0.5, 0.01, 1e-9}) {
        const ProbeResult r = analyzeImage(sky, autoModel(E, Layout::Equirect));
        ASSERT_TRUE(r.model.has_value());
        EXPECT_FALSE(r.model->candidates[2].available);
        EXPECT_NE(r.model->candidates[2].reason.find("no_dominant_light"), std::string::npos);
        EXPECT_FALSE(chosen(r).sun) << E;
        EXPECT_FALSE(r.sun.has_value()) << E;
    }
    const ProbeResult small = analyzeImage(sky, autoModel(0.01, Layout::Equirect));
    EXPECT_GT(small.model->candidates[0].error.worst, 0.01);
    EXPECT_EQ(chosen(small).order, 2);
    EXPECT_TRUE(small.model->met);
    const ProbeResult none = analyzeImage(sky, autoModel(1e-9, Layout::Equirect));
    EXPECT_FALSE(none.model->met);
    EXPECT_EQ(chosen(none).order, 2);  // the more accurate of the two SH
    EXPECT_LT(none.model->candidates[1].error.worst, none.model->candidates[0].error.worst);
}

// The error is of the lighting delivered, whatever its frame, rotation or normalisation.
TEST(ModelChoice, ErrorsDoNotDependOnFrameRotationOrNormalisation) {
    const Image image = skyAndSun(Layout::Equirect, 256, 128);
    const ProbeResult plain = analyzeImage(image, autoModel(0.05, Layout::Equirect));
    ProbeOptions o = autoModel(0.05, Layout::Equirect);
    o.frame = Frame::Paper;
    o.rotateDegrees = 75;
    o.normalize = true;
    const ProbeResult turned = analyzeImage(image, o);
    for (std::size_t i = 0; i < 3; ++i)
        EXPECT_NEAR(plain.model->candidates[i].error.worst, turned.model->candidates[i].error.worst,
                    1e-9 + 1e-9 * plain.model->candidates[i].error.worst);
    EXPECT_EQ(plain.model->chosen, turned.model->chosen);
}

TEST(ModelChoice, WithoutAutoThereIsNoChoice) {
    const Image sky = probe_test::renderSky(Layout::Equirect, 128, 64);
    EXPECT_FALSE(analyzeImage(sky, ProbeOptions{}).model.has_value());
}

TEST(ModelChoice, ChooseModelTakesTheFirstWithinElseTheMostAccurate) {
    ModelChoice m;
    m.maxError = 0.1;
    m.candidates = {{1, false, true, "", {{0.3, 0.3, 0.3}, 0.3}},
                    {2, false, true, "", {{0.2, 0.2, 0.2}, 0.2}},
                    {2, true, true, "", {{0.05, 0.05, 0.05}, 0.05}}};
    chooseModel(m);
    EXPECT_EQ(m.chosen, 2);
    EXPECT_TRUE(m.met);
    m.maxError = 0.25;
    chooseModel(m);
    EXPECT_EQ(m.chosen, 1);
    m.maxError = 0.01;
    chooseModel(m);
    EXPECT_EQ(m.chosen, 2);
    EXPECT_FALSE(m.met);
    m.candidates[2].available = false;
    chooseModel(m);
    EXPECT_EQ(m.chosen, 1);
    EXPECT_FALSE(m.met);
}

// Real probes: the figures are printed; rooitou_park at E = 0.05 takes the sun (SH only about
// 29%, sun + residual 3.4%); the maximum over kModelErrorNormals normals is within
// kStableWithin of the maximum over four times as many.
constexpr double kStableWithin = 0.003;
TEST(ModelChoice, RealProbes) {
    const std::string dir = probe_test::sharedProbesDir();
    if (dir.empty()) GTEST_SKIP() << "../shared/probes is absent: real probes not checked";
    const std::vector<glm::dvec3> many = detail::fibonacciSphere(4 * kModelErrorNormals);
    for (const char* file : {"polyhaven/rooitou_park_1k.hdr", "polyhaven/venice_sunset_1k.hdr",
                             "polyhaven/kiara_1_dawn_1k.hdr", "polyhaven/studio_small_03_1k.hdr",
                             "polyhaven/st_fagans_interior_1k.hdr", "probulator/uffizi.hdr",
                             "debevec/grace_strip.exr"}) {
        const auto bytes = probe_test::readFileBytes(dir + "/" + file);
        ProbeOptions o;
        o.autoModel = true;
        o.maxError = 0.05;
        o.frame = Frame::Paper;
        const ProbeResult r = analyzeProbe(bytes, o);
        ASSERT_TRUE(r.model.has_value());
        const ModelChoice& m = *r.model;
        std::printf(
            "%s: order 1 %.4f, order 2 %.4f (R %.4f G %.4f B %.4f), sun %s -> order %d%s "
            "(%.1f ms)\n",
            file, m.candidates[0].error.worst, m.candidates[1].error.worst,
            m.candidates[1].error.byChannel.x, m.candidates[1].error.byChannel.y,
            m.candidates[1].error.byChannel.z,
            m.candidates[2].available ? std::to_string(m.candidates[2].error.worst).c_str()
                                      : m.candidates[2].reason.c_str(),
            chosen(r).order, chosen(r).sun ? " + sun" : "", m.millis);
        // Stability: the same errors over 4x the normals.
        const Decoded d = decodeImage(bytes, {});
        const Layout layout = r.layout.layout;
        const std::vector<glm::dvec3> E = IrradianceReference(d.image, layout).at(many);
        ProbeOptions fixed = o;
        fixed.autoModel = false;
        fixed.sun = true;
        const ProbeResult two = analyzeProbe(bytes, fixed);
        const double order2 = channelError(E, many, [&](glm::dvec3 n) {
                                  return evaluateIrradiance(two.radiance, n);
                              }).worst;
        std::printf("  order 2 over %zu normals %.4f\n", many.size(), order2);
        EXPECT_NEAR(order2, m.candidates[1].error.worst, kStableWithin) << file;
        if (two.sun->sun) {
            const Sun& s = *two.sun->sun;
            const double withSun =
                channelError(E, many, [&](glm::dvec3 n) {
                    return sunModelIrradiance(two.sun->residual, s.direction, s.irradiance, n);
                }).worst;
            std::printf("  sun over %zu normals %.4f\n", many.size(), withSun);
            EXPECT_NEAR(withSun, m.candidates[2].error.worst, kStableWithin) << file;
        }
        if (std::string(file) == "polyhaven/rooitou_park_1k.hdr") {
            EXPECT_TRUE(chosen(r).sun);
            EXPECT_GT(m.candidates[1].error.worst, 0.2);
            EXPECT_LT(m.candidates[2].error.worst, 0.05);
        }
        if (!m.candidates[2].available) {
            EXPECT_FALSE(chosen(r).sun) << file;
        }
    }
}

}  // namespace
}  // namespace probe
