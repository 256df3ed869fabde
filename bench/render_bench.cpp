// render-bench: context start-up, first and warm preview render times of probe_render, as a
// table naming the GL renderer and the machine. Medians of several runs; not part of the tests.
//   render-bench [--runs N] [--warm N] [--platform auto|device|surfaceless]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "probe/irradiance.h"
#include "probe/layout.h"
#include "probe/render/renderer.h"
#include "probe/resample.h"
#include "timing.h"
#include "machine.h"

namespace {

using namespace probe;
using namespace probe::render;
using probe::bench::Clock;
using probe::bench::median;
using probe::bench::msSince;

struct Options {
    int runs = 5;   // fresh renderers (start-up and first renders), at least 2
    int warm = 15;  // warm renders per size per renderer
    EglPlatform platform = EglPlatform::Auto;
};

std::string machine() {
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    return std::string(host) + ", " + probe::bench::cpuModel() + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads";
}

PreviewRequest request(int size, bool background) {
    RadianceSH L(2);
    L.L = {{1.0, 0.9, 0.8}, {0.3, -0.2, 0.1}, {0.25, 0.3, -0.1}, {-0.3, 0.1, 0.2}, {0.08, -0.05, 0.04},
           {-0.06, 0.07, 0.05}, {0.1, 0.02, -0.08}, {0.05, -0.09, 0.06}, {-0.07, 0.04, 0.09}};
    static const std::shared_ptr<const Image> environment = [] {
        Image source(1024, 512);
        for (int y = 0; y < source.height; ++y) {
            for (int x = 0; x < source.width; ++x) {
                const glm::dvec3 d = texelGeometry(Layout::Equirect, source.width, source.height, x, y).direction;
                float* t = source.texel(x, y);
                t[0] = float(1.0 + d.x);
                t[1] = float(1.0 + d.y);
                t[2] = float(1.0 + d.z);
            }
        }
        return std::make_shared<const Image>(resampleToEquirect(source, Layout::Equirect, Frame::ThreeJs));
    }();
    PreviewRequest r;
    r.matrices = irradianceMatrices(L);
    r.size = size;
    r.exposureEv = 0.0;
    r.background = background;
    if (background) {
        r.backgroundEquirect = environment;
        r.backgroundKey = "bench";
    }
    return r;
}

struct Row {
    int size;
    bool background;
    std::vector<double> first, warm, draw, encode;
    std::size_t pngBytes = 0;
};

bool parse(int argc, char** argv, Options& o) {
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--runs" && i + 1 < argc) o.runs = std::max(2, std::atoi(argv[++i]));
        else if (a == "--warm" && i + 1 < argc) o.warm = std::max(1, std::atoi(argv[++i]));
        else if (a == "--platform" && i + 1 < argc) {
            std::string p = argv[++i];
            if (p == "auto") o.platform = EglPlatform::Auto;
            else if (p == "device") o.platform = EglPlatform::Device;
            else if (p == "surfaceless") o.platform = EglPlatform::Surfaceless;
            else return false;
        } else return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    Options options;
    if (!parse(argc, argv, options)) {
        std::fprintf(stderr, "usage: render-bench [--runs N] [--warm N] [--platform auto|device|surfaceless]\n");
        return 2;
    }
    std::vector<Row> rows = {{256, false, {}, {}, {}, {}}, {1024, false, {}, {}, {}, {}},
                             {256, true, {}, {}, {}, {}}, {1024, true, {}, {}, {}, {}}};
    std::vector<double> startup, context;
    double display = 0.0;
    std::string description;
    for (int run = 0; run < options.runs; ++run) {
        RendererOptions ro;
        ro.platform = options.platform;
        ro.threads = 1;
        auto begin = Clock::now();
        std::unique_ptr<Renderer> renderer = Renderer::create(ro);
        startup.push_back(msSince(begin));
        if (!renderer->available()) {
            std::fprintf(stderr, "render-bench: renderer unavailable: %s\n", renderer->unavailableReason().c_str());
            return 3;
        }
        if (run == 0) display = renderer->startup().displayMs;
        context.push_back(renderer->startup().contextMs);
        description = renderer->description();
        for (Row& row : rows) {
            for (int i = 0; i <= options.warm; ++i) {
                auto start = Clock::now();
                RenderResult r = renderer->renderNow(request(row.size, row.background));
                const double ms = msSince(start);
                if (!r.ok()) {
                    std::fprintf(stderr, "render-bench: %s\n", r.error.c_str());
                    return 3;
                }
                if (i == 0) {
                    row.first.push_back(ms);
                    continue;
                }
                row.warm.push_back(ms);
                row.draw.push_back(r.timings.drawMs);
                row.encode.push_back(r.timings.encodeMs);
                row.pngBytes = r.png.size();
            }
        }
    }
    std::printf("renderer: %s\nmachine:  %s\n", description.c_str(), machine().c_str());
    std::printf("runs: %d fresh renderers (1 thread), %d warm renders per size each; medians\n\n",
                options.runs, options.warm);
    std::printf("EGL display open (once per process)            %8.1f ms\n", display);
    std::printf("first Renderer::create (display + context)     %8.1f ms\n", startup.front());
    std::printf("later Renderer::create (context + shaders)     %8.1f ms  (median; render thread %.1f ms)\n",
                median(std::vector<double>(startup.begin() + 1, startup.end())), median(context));
    std::printf("first: the first render of that row on a fresh renderer (row 1 is its very first render)\n\n");
    std::printf("| size | background | first ms | warm ms | warm draw+readback ms | warm PNG encode ms | PNG bytes |\n");
    std::printf("|-----:|-----------:|---------:|--------:|----------------------:|-------------------:|----------:|\n");
    for (const Row& row : rows) {
        std::printf("| %4d | %10d | %8.1f | %7.1f | %21.1f | %18.1f | %9zu |\n", row.size, row.background ? 1 : 0,
                    median(row.first), median(row.warm), median(row.draw), median(row.encode), row.pngBytes);
    }
    return 0;
}
