// projection-bench: throughput of the SH projection per layout and size against the memory
// floor (one vectorised pass over the same floats) and a per-pixel-trig double loop (the
// straightforward baseline, seed_loop.h); coefficient error against time for the variants
// (float/double sums, exact/midpoint solid angles, tables/per-texel geometry, box-filtered
// input); decode time and peak memory per format; the irradiance error model on the real
// probes. Medians of several runs, baselines in the same run. Writes
// bench/out/projection_error_time.svg.
//
//   projection-bench [--quick]
//                    [--anchor | --only anchor|throughput|error|small|decode|probes|tolerance]
//                    [--max-width N] [--stream-width N] [--probes DIR] [--out DIR]
//   (tolerance: the removed tolerance=EPS mode against the default, tolerance_rows.h)
//   (--anchor: only the 2048x1024 anchor case; run from the project root for ../shared/probes)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "probe/decode.h"
#include "probe/error_model.h"
#include "probe/layout.h"
#include "probe/projection.h"
#include "probe/sh.h"
#include "probe/stream.h"
#include "seed_loop.h"
#include "timing.h"
#include "machine.h"
#include "tolerance_rows.h"

namespace {

using namespace probe;
using probe::bench::Clock;
using probe::bench::median;
using probe::bench::msSince;
using std::numbers::pi;

// Median over `runs` runs of f (after one warm-up run when warm).
double timeIt(int runs, const std::function<void()>& f, bool warm = true) {
    if (warm) f();
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = Clock::now();
        f();
        t.push_back(msSince(t0));
    }
    return median(t);
}

int threadCount() { return int(std::max(1u, std::thread::hardware_concurrency())); }

// ---------------------------------------------------------------- baselines

typedef float v4f __attribute__((vector_size(16)));

// The memory floor: one vectorised pass summing every float, split over `threads`.
__attribute__((noinline)) float sumFloats(const float* p, std::size_t n) {
    v4f a = {0, 0, 0, 0}, b = a, c = a, d = a;
    std::size_t i = 0;
    for (; i + 16 <= n; i += 16) {
        v4f x, y, z, w;
        std::memcpy(&x, p + i, 16);
        std::memcpy(&y, p + i + 4, 16);
        std::memcpy(&z, p + i + 8, 16);
        std::memcpy(&w, p + i + 12, 16);
        a += x, b += y, c += z, d += w;
    }
    const v4f s = (a + b) + (c + d);
    float r = (s[0] + s[1]) + (s[2] + s[3]);
    for (; i < n; ++i) r += p[i];
    return r;
}

float floorPass(const Image& image, int threads) {
    const std::size_t n = image.rgb.size();
    std::vector<float> part(threads);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
        pool.emplace_back([&, t] {
            const std::size_t a = n * t / threads, b = n * (t + 1) / threads;
            part[t] = sumFloats(image.rgb.data() + a, b - a);
        });
    part[0] = sumFloats(image.rgb.data(), n / threads);
    for (auto& th : pool) th.join();
    float s = 0;
    for (float v : part) s += v;
    return s;
}

// The baseline (seed_loop.h): single-threaded, trigonometry and double sums per pixel.
std::vector<double> trigLoop(const Image& image, Layout layout) {
    return probe_bench::seedTrigLoop(image, layout);
}

// ---------------------------------------------------------------- images

Image randomImage(int w, int h) {
    Image im(w, h);
    std::uint32_t s = 2463534242u;
    for (float& v : im.rgb) {
        s ^= s << 13, s ^= s >> 17, s ^= s << 5;
        v = float(s >> 8) * (1.0f / 16777216.0f);
    }
    return im;
}

// A 0.5-degree sun of `sun` times a uniform sky of 1, at elevation 30, azimuth 40 degrees
// (equirect, texels covered by the sun supersampled 16 x 16).
Image sunImage(int w, int h, double sun) {
    Image im(w, h);
    const glm::dvec3 s = glm::normalize(glm::dvec3(std::cos(0.52) * std::cos(0.70), std::sin(0.52),
                                                   std::cos(0.52) * std::sin(0.70)));
    const double cosAlpha = std::cos(0.25 * pi / 180.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = texelGeometry(Layout::Equirect, w, h, x, y).direction;
            double value = 1.0;
            if (glm::dot(d, s) > std::cos(0.25 * pi / 180.0 + 4.0 * pi / h)) {
                int in = 0;
                for (int j = 0; j < 16; ++j)
                    for (int i = 0; i < 16; ++i) {
                        const double phi = 2 * pi * (x + (i + 0.5) / 16) / w - pi;
                        const double theta = pi * (y + (j + 0.5) / 16) / h;
                        const glm::dvec3 e(-std::cos(phi) * std::sin(theta), std::cos(theta),
                                           std::sin(phi) * std::sin(theta));
                        if (glm::dot(e, s) >= cosAlpha) ++in;
                    }
                value += sun * in / 256.0;
            }
            float* p = im.texel(x, y);
            p[0] = p[1] = p[2] = float(value);
        }
    return im;
}

double relError(const std::vector<double>& a, const RadianceSH& ref) {
    RadianceSH A(2);
    for (int k = 0; k < 9; ++k) A.L[k] = {a[k * 3], a[k * 3 + 1], a[k * 3 + 2]};
    return relativeCoefficientError(A, ref);
}

// ---------------------------------------------------------------- SVG

struct Point {
    std::string label;
    double ms, error;
};

void writeSvg(const std::string& path, const std::vector<Point>& points, const std::string& title) {
    const double W = 760, H = 480, left = 80, right = 220, top = 40, bottom = 60;
    double t0 = 1e9, t1 = 0, e0 = 1e9, e1 = 0;
    for (const auto& p : points) {
        t0 = std::min(t0, p.ms), t1 = std::max(t1, p.ms);
        e0 = std::min(e0, std::max(p.error, 1e-17)), e1 = std::max(e1, std::max(p.error, 1e-17));
    }
    const double lt0 = std::floor(std::log10(t0)), lt1 = std::ceil(std::log10(t1));
    const double le0 = std::floor(std::log10(e0)), le1 = std::ceil(std::log10(e1));
    auto X = [&](double ms) { return left + (std::log10(ms) - lt0) / std::max(1.0, lt1 - lt0) * (W - left - right); };
    auto Yp = [&](double e) {
        return top + (le1 - std::log10(std::max(e, 1e-17))) / std::max(1.0, le1 - le0) * (H - top - bottom);
    };
    std::ofstream o(path);
    o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
      << "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
    o << "<text x='" << left << "' y='22' font-size='14'>" << title << "</text>\n";
    for (double e = lt0; e <= lt1; ++e)
        o << "<line x1='" << X(std::pow(10, e)) << "' y1='" << top << "' x2='" << X(std::pow(10, e))
          << "' y2='" << H - bottom << "' stroke='#ddd'/><text x='" << X(std::pow(10, e)) - 10 << "' y='"
          << H - bottom + 16 << "'>1e" << int(e) << "</text>\n";
    for (double e = le0; e <= le1; ++e)
        o << "<line x1='" << left << "' y1='" << Yp(std::pow(10, e)) << "' x2='" << W - right << "' y2='"
          << Yp(std::pow(10, e)) << "' stroke='#ddd'/><text x='" << left - 40 << "' y='"
          << Yp(std::pow(10, e)) + 4 << "'>1e" << int(e) << "</text>\n";
    o << "<text x='" << (W - right + left) / 2 - 40 << "' y='" << H - 20 << "'>time (ms, log)</text>\n";
    o << "<text x='14' y='" << H / 2 << "' transform='rotate(-90 14 " << H / 2
      << ")'>relative coefficient error (log)</text>\n";
    const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
    int i = 0;
    for (const auto& p : points) {
        const char* c = colours[i % 8];
        o << "<circle cx='" << X(p.ms) << "' cy='" << Yp(p.error) << "' r='4' fill='" << c << "'/>\n";
        o << "<text x='" << W - right + 10 << "' y='" << top + 14 * i << "' fill='" << c << "'>" << p.label
          << "</text>\n";
        o << "<text x='" << X(p.ms) + 6 << "' y='" << Yp(p.error) - 4 << "' fill='" << c << "'>" << i + 1
          << "</text>\n";
        ++i;
    }
    o << "</svg>\n";
}

// ---------------------------------------------------------------- parts

// The anchor case (2048 x 1024 float equirect, order 2), interleaved so that load from other
// processes hits all alike: rounds of (project, project 1 thread, floor, floor 1 thread); min
// and median of each.
void headline(bool quick) {
    const int W = 2048, H = 1024, threads = threadCount();
    const Image im = randomImage(W, H);
    (void)project(im, Layout::Equirect, 2);
    ProjectOptions one;
    one.threads = 1;
    std::vector<double> tp, tp1, tf, tf1, tt;
    const int rounds = quick ? 7 : 41;
    for (int r = 0; r < rounds; ++r) {
        auto t0 = Clock::now();
        (void)project(im, Layout::Equirect, 2);
        tp.push_back(msSince(t0));
        t0 = Clock::now();
        (void)project(im, Layout::Equirect, one);
        tp1.push_back(msSince(t0));
        t0 = Clock::now();
        volatile float a = floorPass(im, threads);
        (void)a;
        tf.push_back(msSince(t0));
        t0 = Clock::now();
        volatile float b = floorPass(im, 1);
        (void)b;
        tf1.push_back(msSince(t0));
    }
    for (int r = 0; r < (quick ? 1 : 5); ++r) {
        const auto t0 = Clock::now();
        (void)trigLoop(im, Layout::Equirect);
        tt.push_back(msSince(t0));
    }
    auto mn = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
    std::printf("\n## Anchor: 2048x1024 float RGB equirect, order 2 (%d interleaved rounds)\n\n", rounds);
    std::printf("| pass | min ms | median ms |\n|---|---|---|\n");
    std::printf("| projection, %d threads | %.2f | %.2f |\n", threads, mn(tp), median(tp));
    std::printf("| projection, 1 thread | %.2f | %.2f |\n", mn(tp1), median(tp1));
    std::printf("| floor (one vectorised pass over the 25 MB), %d threads | %.2f | %.2f |\n", threads, mn(tf), median(tf));
    std::printf("| floor, 1 thread | %.2f | %.2f |\n", mn(tf1), median(tf1));
    std::printf("| per-pixel-trig double loop, 1 thread | %.1f | %.1f |\n", mn(tt), median(tt));
    std::printf("\nRatios (medians): projection / floor at %d threads %.2f, 1 thread %.2f; trig loop / projection "
                "%.0fx (%d threads), %.0fx (1 thread).\n",
                threads, median(tp) / median(tf), median(tp1) / median(tf1), median(tt) / median(tp), threads,
                median(tt) / median(tp1));
    std::fflush(stdout);
}

void throughput(int maxWidth, bool quick) {
    const int threads = threadCount();
    std::printf("\n## Throughput (Mpix/s; median of runs; %d threads for projection and floor)\n\n", threads);
    std::printf("| layout | size | Mpix | project ms (cold) | project ms | Mpix/s | floor ms (%dT) | floor ms (1T) | "
                "ratio to floor (%dT) | trig loop ms (1T) | speed-up vs trig |\n",
                threads, threads);
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    struct Case {
        Layout layout;
        int w, h;
    };
    std::vector<Case> cases;
    for (int w = 1024; w <= maxWidth; w *= 2) cases.push_back({Layout::Equirect, w, w / 2});
    for (int w = 1024; w <= std::min(maxWidth, 8192); w *= 2) cases.push_back({Layout::Angular, w, w});
    for (int w = 1536; w <= std::min(maxWidth, 12288); w *= 2) cases.push_back({Layout::Strip, w, w / 6});
    for (const Case& c : cases) {
        const Image im = randomImage(c.w, c.h);
        const double mpix = double(im.texelCount()) / 1e6;
        const int runs = quick ? 3 : (mpix > 40 ? 3 : (mpix > 10 ? 5 : 11));
        clearProjectionCache();
        auto t0 = Clock::now();
        (void)project(im, c.layout, 2);
        const double cold = msSince(t0);
        const double proj = timeIt(runs, [&] { (void)project(im, c.layout, 2); });
        const double floorN = timeIt(runs, [&] { volatile float s = floorPass(im, threads); (void)s; });
        const double floor1 = timeIt(runs, [&] { volatile float s = floorPass(im, 1); (void)s; });
        double trig = 0;
        const bool doTrig = mpix <= (quick ? 2.2 : 8.5);
        if (doTrig) trig = timeIt(quick ? 1 : 3, [&] { (void)trigLoop(im, c.layout); }, false);
        char trigText[64] = "-", speedText[64] = "-";
        if (doTrig) {
            std::snprintf(trigText, sizeof trigText, "%.1f", trig);
            std::snprintf(speedText, sizeof speedText, "%.0fx", trig / proj);
        }
        std::printf("| %s | %dx%d | %.1f | %.1f | %.2f | %.0f | %.2f | %.2f | %.2f | %s | %s |\n",
                    std::string(layoutName(c.layout)).c_str(), c.w, c.h, mpix, cold, proj, mpix / proj * 1e3,
                    floorN, floor1, proj / floorN, trigText, speedText);
        std::fflush(stdout);
    }
}

void errorAgainstTime(const std::string& outDir, bool quick) {
    const int W = 2048, H = 1024;
    const Image sun = sunImage(W, H, 5e4);
    std::printf("\n## Error against time: 2048x1024 equirect, 0.5-degree sun of 5e4 x the sky\n\n");
    std::printf("Reference: per-texel geometry (texelGeometry, exact solid angles) in double. Error: max over "
                "coefficients and channels of |L - L_ref| / max |L_ref| (order 2). Times: median, %d threads "
                "unless noted.\n\n",
                threadCount());
    ProjectOptions refOptions;
    refOptions.geometry = GeometrySource::PerTexel;
    refOptions.precision = SumPrecision::Double;
    const auto t0 = Clock::now();
    const RadianceSH ref = project(sun, Layout::Equirect, refOptions).radiance;
    const double refMs = msSince(t0);
    const int runs = quick ? 3 : 9;
    std::vector<Point> points;
    auto variant = [&](const std::string& label, ProjectOptions o) {
        RadianceSH L;
        const double ms = timeIt(runs, [&] { L = project(sun, Layout::Equirect, o).radiance; });
        points.push_back({label, ms, relativeCoefficientError(L, ref)});
    };
    ProjectOptions o;
    variant("tables, float sums (default)", o);
    o.lanes = 4;
    variant("tables, float sums, 4 lanes (SSE2)", o);
    o = {};
    o.threads = 1;
    variant("tables, float sums, 1 thread", o);
    o = {};
    o.precision = SumPrecision::Double;
    variant("tables, double sums", o);
    o = {};
    o.solidAngles = SolidAngleRule::Midpoint;
    variant("tables, float, midpoint solid angles", o);
    o.precision = SumPrecision::Double;
    variant("tables, double, midpoint solid angles", o);
    {
        std::vector<double> L;
        const double ms = timeIt(quick ? 1 : 3, [&] { L = trigLoop(sun, Layout::Equirect); }, false);
        points.push_back({"per-pixel trig loop, double, 1 thread", ms, relError(L, ref)});
    }
    points.push_back({"per-texel geometry (seed), double, 1 run", refMs, 0.0});
    for (int k = 2; k <= 32; k *= 2) {
        RadianceSH L;
        const double ms = timeIt(runs, [&] {
            const Image coarse = boxDownsample(sun, Layout::Equirect, k);
            L = project(coarse, Layout::Equirect, 2).radiance;
        });
        points.push_back({"box-filtered by " + std::to_string(k) + " (filter + project)", ms,
                          relativeCoefficientError(L, ref)});
    }
    std::printf("| # | variant | ms | relative error |\n|---|---|---|---|\n");
    for (std::size_t i = 0; i < points.size(); ++i)
        std::printf("| %zu | %s | %.2f | %.2e |\n", i + 1, points[i].label.c_str(), points[i].ms, points[i].error);
    std::filesystem::create_directories(outDir);
    const std::string svg = outDir + "/projection_error_time.svg";
    std::vector<Point> plotted;
    for (const auto& p : points)
        if (p.error > 0) plotted.push_back(p);
    writeSvg(svg, plotted, "SH projection: error against time (2048x1024 equirect, 5e4 sun)");
    std::printf("\n(plot: %s; the reference itself, error 0, is left out)\n", svg.c_str());
}

// The estimator every peer uses, and this library did before it integrated texels: the basis
// at each texel's centre times the texel's exact solid angle, in double, texel by texel.
RadianceSH centreOfTexelProjection(const Image& im, Layout layout) {
    RadianceSH L(2);
    double Y[kMaxCoefficients];
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const TexelGeometry g = texelGeometry(layout, im.width, im.height, x, y);
            if (g.solidAngle <= 0) continue;
            shEvaluate(2, g.direction, Y);
            const float* p = im.texel(x, y);
            for (int k = 0; k < 9; ++k) L.L[k] += glm::dvec3(p[0], p[1], p[2]) * (g.solidAngle * Y[k]);
        }
    return L;
}

// Small probes, where a texel's centre is a poor stand-in for the texel: the error of each
// estimator against each texel's integral of the basis (the per-texel oracle in double).
void smallProbes(bool quick) {
    struct Case {
        std::string name;
        Layout layout;
        Image image;
    };
    std::vector<Case> cases;
    cases.push_back({"64x32 equirect, 0.5-degree sun of 5e4", Layout::Equirect, sunImage(64, 32, 5e4)});
    for (int F : {8, 16, 32}) {
        Image faces = randomImage(6 * F, F);
        for (int c = 0; c < 3; ++c) faces.texel(0, 0)[c] = 1e6f;  // +X's corner texel
        cases.push_back({"6x" + std::to_string(F) + "x" + std::to_string(F) +
                             " cube faces, random sky + a 1e6 corner texel",
                         Layout::Strip, faces});
    }
    for (Layout l : {Layout::Angular, Layout::MirrorBall}) {
        Image disc(256, 256);
        std::fill(disc.rgb.begin(), disc.rgb.end(), 1.0f);
        for (int c = 0; c < 3; ++c) disc.texel(217, 37)[c] = 1e9f;  // far corner at r = 0.99991
        cases.push_back({"256x256 " + std::string(layoutName(l)) + ", a 1e9 texel just inside the rim", l, disc});
    }
    const int runs = quick ? 5 : 21;
    std::printf("\n## Small probes: each texel's integral against its centre (order 2, %d threads)\n\n", threadCount());
    std::printf("Reference: the per-texel oracle in double (each texel's integral of the basis). Error: max over "
                "coefficients and channels of |L - L_ref| / max |L_ref|. Times: median of %d warm calls (ms).\n\n",
                runs);
    std::printf("| probe | centre of texel (double) | ours, float (default) | ms | ours, double | ms |\n|---|---|---|---|---|---|\n");
    for (const Case& c : cases) {
        ProjectOptions ref;
        ref.geometry = GeometrySource::PerTexel;
        ref.precision = SumPrecision::Double;
        const RadianceSH exact = project(c.image, c.layout, ref).radiance;
        ProjectOptions dbl;
        dbl.precision = SumPrecision::Double;
        RadianceSH f, d;
        (void)project(c.image, c.layout, 2);
        (void)project(c.image, c.layout, dbl);
        const double fms = timeIt(runs, [&] { f = project(c.image, c.layout, 2).radiance; });
        const double dms = timeIt(runs, [&] { d = project(c.image, c.layout, dbl).radiance; });
        std::printf("| %s | %.1e | %.1e | %.3f | %.1e | %.3f |\n", c.name.c_str(),
                    relativeCoefficientError(centreOfTexelProjection(c.image, c.layout), exact),
                    relativeCoefficientError(f, exact), fms, relativeCoefficientError(d, exact), dms);
        std::fflush(stdout);
    }
}

// Peak RSS (KiB) and wall time (ms) of this program re-run as `--child MODE PATH` in a fresh
// process (a forked copy would inherit OpenEXR's thread pool without its threads).
long childPeak(const std::string& mode, const std::string& path, double& ms) {
    const auto t0 = Clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/proc/self/exe", "projection-bench", "--child", mode.c_str(), path.c_str(), (char*)nullptr);
        _exit(127);
    }
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    ms = msSince(t0);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? usage.ru_maxrss : -1;
}

int childMain(const std::string& mode, const std::string& path) {
    if (mode == "stream") {
        StreamOptions so;
        return std::isfinite(projectFile(path, so).radiance.L[0].x) ? 0 : 1;
    }
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const Decoded d = decodeImage(bytes, {});
    return std::isfinite(project(d.image, Layout::Equirect, 2).radiance.L[0].x) ? 0 : 1;
}

void decodeFormats(bool quick, int streamWidth) {
    const int W = 2048, H = 1024;
    std::printf("\n## Decode against projection, 2048x1024 (float RGB 25 MB decoded)\n\n");
    Image im(W, H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float* p = im.texel(x, y);
            const float sky = 0.2f + 0.8f * float(H - y) / float(H);
            const float n = float((x * 7919 + y * 104729) % 1000) / 1000.0f;
            p[0] = sky * (0.6f + 0.1f * n), p[1] = sky * (0.7f + 0.1f * n), p[2] = sky * (1.0f + 0.1f * n);
        }
    struct Format {
        std::string name, ext, compression;
        OIIO::TypeDesc type;
    };
    const std::vector<Format> formats = {{"HDR (RGBE)", "hdr", "", OIIO::TypeDesc::FLOAT},
                                         {"EXR half zip", "exr", "zip", OIIO::TypeDesc::HALF},
                                         {"EXR half piz", "exr", "piz", OIIO::TypeDesc::HALF},
                                         {"EXR half dwaa", "exr", "dwaa", OIIO::TypeDesc::HALF},
                                         {"EXR float zip", "exr", "zip", OIIO::TypeDesc::FLOAT},
                                         {"PNG 8-bit", "png", "", OIIO::TypeDesc::UINT8}};
    const std::string dir = std::filesystem::temp_directory_path() / "projection-bench";
    std::filesystem::create_directories(dir);
    std::printf("| format | file MB | decode ms | project ms | peak RSS MiB (decode + project, child) |\n");
    std::printf("|---|---|---|---|---|\n");
    for (const Format& f : formats) {
        const std::string path = dir + "/probe-" + f.compression + "." + f.ext;
        {
            auto out = OIIO::ImageOutput::create(path);
            OIIO::ImageSpec spec(W, H, 3, f.type);
            if (!f.compression.empty()) spec.attribute("compression", f.compression);
            if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, im.rgb.data())) {
                std::printf("| %s | could not write | | | |\n", f.name.c_str());
                continue;
            }
            out->close();
        }
        std::ifstream in(path, std::ios::binary);
        const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        Decoded d;
        const double dec = timeIt(quick ? 1 : 5, [&] { d = decodeImage(bytes, {}); });
        const double proj = timeIt(quick ? 3 : 9, [&] { (void)project(d.image, Layout::Equirect, 2); });
        double ignored = 0;
        const long peak = childPeak("whole", path, ignored);
        std::printf("| %s | %.1f | %.1f | %.2f | %.0f |\n", f.name.c_str(), double(bytes.size()) / 1e6, dec, proj,
                    double(peak) / 1024.0);
        std::fflush(stdout);
    }
    // Streaming: project while decoding scanlines, memory bounded (stream.h).
    const int SW = streamWidth, SH = streamWidth / 2;
    std::printf("\n## Streaming %dx%d (decode by scanline and project; peak RSS of a child process)\n\n", SW, SH);
    std::printf("| format | file MB | stream: process ms | stream: peak RSS MiB | whole image: process ms | whole image: peak RSS MiB |\n|---|---|---|---|---|---|\n");
    for (const Format& f : {formats[0], formats[1]}) {
        const std::string path = dir + "/big-" + f.compression + "." + f.ext;
        {
            auto out = OIIO::ImageOutput::create(path);
            OIIO::ImageSpec spec(SW, SH, 3, f.type);
            if (!f.compression.empty()) spec.attribute("compression", f.compression);
            if (!out || !out->open(path, spec)) continue;
            std::vector<float> row(std::size_t(SW) * 3);
            for (int y = 0; y < SH; ++y) {
                for (int x = 0; x < SW; ++x) {
                    const float* p = im.texel(x * W / SW, y * H / SH);
                    std::memcpy(&row[std::size_t(x) * 3], p, 12);
                }
                out->write_scanline(y, 0, OIIO::TypeDesc::FLOAT, row.data());
            }
            out->close();
        }
        const double mb = double(std::filesystem::file_size(path)) / 1e6;
        double ms = 0, wholeMs = 0;
        const long peak = childPeak("stream", path, ms);
        const long whole = childPeak("whole", path, wholeMs);
        std::printf("| %s | %.0f | %.0f | %.0f | %.0f | %.0f |\n", f.name.c_str(), mb, ms, double(peak) / 1024.0,
                    wholeMs, double(whole) / 1024.0);
        std::fflush(stdout);
        std::filesystem::remove(path);
    }
}

void realProbes(const std::string& dir) {
    std::printf("\n## Irradiance error of the SH approximation on the real probes (error_model.h)\n\n");
    if (!std::filesystem::exists(dir)) {
        std::printf("(skipped: %s is absent)\n", dir.c_str());
        return;
    }
    std::printf("Brute-force irradiance on the box-filtered copy at 64 Fibonacci normals; luminance; "
                "|E_sh - E_bf| relative to the mean E_bf. mean / max per order.\n\n");
    std::printf("| probe | layout | reference | order 0 | order 1 | order 2 | order 4 | ms |\n|---|---|---|---|---|---|---|---|\n");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if ((ext == ".hdr" || ext == ".exr") && e.path().string().find("_cube") == std::string::npos)
            files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        Decoded d;
        try {
            d = decodeImage(bytes, {});
        } catch (const std::exception& e) {
            std::printf("| %s | could not decode: %s |\n", f.filename().c_str(), e.what());
            continue;
        }
        const LayoutChoice lc = chooseLayout(std::nullopt, d.image.width, d.image.height);
        const IrradianceErrorReport r = irradianceErrors(d.image, lc.layout);
        std::printf("| %s | %s | %dx%d |", f.filename().c_str(), std::string(layoutName(lc.layout)).c_str(),
                    r.referenceWidth, r.referenceHeight);
        for (int o : {0, 1, 2, 4}) std::printf(" %.3f / %.3f |", r.byOrder[o].mean, r.byOrder[o].max);
        std::printf(" %.1f |\n", r.millis);
    }
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    std::string only;  // anchor|throughput|error|small|decode|probes|tolerance; empty: all
    int maxWidth = 16384, streamWidth = 8192;
    std::string probes = "../shared/probes", out = "bench/out";
    if (argc == 4 && std::string(argv[1]) == "--child") return childMain(argv[2], argv[3]);
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") quick = true;
        else if (a == "--max-width" && i + 1 < argc) maxWidth = std::atoi(argv[++i]);
        else if (a == "--stream-width" && i + 1 < argc) streamWidth = std::atoi(argv[++i]);
        else if (a == "--probes" && i + 1 < argc) probes = argv[++i];
        else if (a == "--out" && i + 1 < argc) out = argv[++i];
        else if (a == "--anchor") only = "anchor";
        else if (a == "--only" && i + 1 < argc) only = argv[++i];
        else {
            std::fprintf(stderr, "usage: projection-bench [--quick] [--anchor | --only PART] [--max-width N] [--stream-width N] [--probes DIR] [--out DIR]\n");
            return 2;
        }
    }
    std::printf("# projection-bench\n\nMachine: %s, %d hardware threads. Build: %s. Timings are medians; "
                "baselines run in the same process, interleaved with the projection.\n",
                probe::bench::cpuModel().c_str(), threadCount(),
#ifdef NDEBUG
                "release"
#else
                "debug"
#endif
    );
    auto run = [&](const char* part) { return only.empty() || only == part; };
    if (run("anchor")) headline(quick);
    if (run("throughput")) throughput(maxWidth, quick);
    if (run("error")) errorAgainstTime(out, quick);
    if (run("small")) smallProbes(quick);
    if (run("decode")) decodeFormats(quick, streamWidth);
    if (run("probes")) realProbes(probes);
    if (run("tolerance"))
        probe::bench::toleranceRows(probes, "web/probes",
                                    (std::filesystem::temp_directory_path() / "tolerance-bench").string(),
                                    quick);
    return 0;
}
