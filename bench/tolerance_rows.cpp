// The removed tolerance mode against the default (tolerance_rows.h). Per probe, interleaved in
// one loop so that load on the machine hits all alike, medians of the runs:
//  - default request: analyzeProbe of the file's bytes with the default options (the fused
//    readers, the error model included);
//  - default projection: project() of the decoded image;
//  - per EPS, the tolerance pyramid of the decoded image (tolerance_levels.h), and a tolerance
//    request as analyzeProbe made it: decodeImage of the bytes (the whole image: tolerance
//    never took the fused readers), the pyramid, and the error model on the whole image
//    (irradianceErrors); the derived forms, a few microseconds and the same in both, left out.
//    A lower estimate: the library's own path took up to 2x as long (bench/out/tolerance.md,
//    run before its removal with it as a column).
// Errors: max over coefficients and channels of |L - L_ref| / max |L_ref| (order 2), against
// the double per-texel oracle (GeometrySource::PerTexel) of the full-resolution pixels; for the
// 8k image against the double-lane tables (which agree with that oracle to ~1e-14 on equirects:
// tests/core/request_precision_test.cpp), the oracle taking minutes there.
#include "tolerance_rows.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "probe/decode.h"
#include "probe/error_model.h"
#include "probe/probe.h"
#include "timing.h"
#include "tolerance_levels.h"

namespace probe::bench {

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

constexpr double kEpsilons[] = {1e-2, 1e-3, 1e-4};
constexpr int kEpsCount = 3;

Bytes readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(in)), {});
}

struct Input {
    std::string name;
    fs::path path;
    bool oracle = true;  // the per-texel oracle as the reference (else double-lane tables)
};

std::vector<Input> inputs(const std::string& shared, const std::string& web,
                          const std::string& tmp) {
    std::vector<Input> out;
    auto add = [&](const fs::path& dir, const std::string& prefix) {
        if (!fs::is_directory(dir)) return;
        std::vector<fs::path> files;
        for (const auto& e : fs::recursive_directory_iterator(dir)) {
            const std::string ext = e.path().extension().string();
            // Cube faces are the *_strip.exr files, side by side.
            if ((ext == ".hdr" || ext == ".exr") &&
                e.path().string().find("_cube") == std::string::npos)
                files.push_back(e.path());
        }
        std::sort(files.begin(), files.end());
        for (const fs::path& f : files)
            out.push_back({prefix + f.lexically_relative(dir).string(), f, true});
    };
    add(shared, "");
    add(web, "web/probes/");
    const fs::path source = fs::path(shared) / "polyhaven" / "rooitou_park_1k.hdr";
    if (fs::exists(source)) {
        fs::create_directories(tmp);
        for (int w : {2048, 4096, 8192}) {
            const fs::path resized = fs::path(tmp) / ("rooitou_park_" + std::to_string(w) + ".hdr");
            const std::string command = "oiiotool '" + source.string() + "' --resize " +
                                        std::to_string(w) + "x" + std::to_string(w / 2) + " -o '" +
                                        resized.string() + "' > /dev/null 2>&1";
            if (fs::exists(resized) || std::system(command.c_str()) == 0)
                out.push_back({"rooitou_park_1k resized to " + std::to_string(w) + "x" +
                                   std::to_string(w / 2) + " (oiiotool)",
                               resized, w < 8192});
        }
    }
    return out;
}

// Medians of `runs` interleaved runs of each function (after one warm-up run of each).
std::vector<double> interleaved(int runs, const std::vector<std::function<void()>>& fs) {
    std::vector<std::vector<double>> t(fs.size());
    for (int r = 0; r <= runs; ++r)
        for (std::size_t i = 0; i < fs.size(); ++i) {
            const auto t0 = Clock::now();
            fs[i]();
            if (r > 0) t[i].push_back(msSince(t0));
        }
    std::vector<double> out;
    for (const auto& v : t) out.push_back(median(v));
    return out;
}

}  // namespace

void toleranceRows(const std::string& sharedProbes, const std::string& webProbes,
                   const std::string& tmp, bool quick) {
    std::printf("\n## tolerance=EPS (removed) against the default, on the real probes\n\n");
    if (!fs::is_directory(sharedProbes))
        std::printf("(%s is absent: only web/probes)\n\n", sharedProbes.c_str());
    const int allRuns = quick ? 3 : 9;
    std::printf(
        "Medians of %d interleaved runs (at most 5 above 4 Mtexels). default request: "
        "analyzeProbe of the bytes, default options; default projection: project() of the "
        "decoded image; pyramid: the tolerance pyramid of the decoded image "
        "(bench/tolerance_levels.h); tolerance request: decodeImage + the pyramid + the error "
        "model on the whole image, as analyzeProbe did with tolerance=EPS. error: of the "
        "coefficients against the double per-texel oracle of the full-resolution pixels (8k: "
        "double-lane tables), relative to the largest. faster: the tolerance request under the "
        "default request.\n\n",
        allRuns);
    std::printf(
        "| probe | size | layout | default request ms | default projection ms | default error | "
        "EPS | level (size) | estimate | pyramid ms | tolerance request ms | error | faster |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    int faster = 0, rows = 0;
    for (const Input& in : inputs(sharedProbes, webProbes, tmp)) {
        const Bytes bytes = readBytes(in.path);
        Decoded d;
        try {
            d = decodeImage(bytes, {});
        } catch (const std::exception& e) {
            std::printf("| %s | could not decode: %s |\n", in.name.c_str(), e.what());
            continue;
        }
        const Image& image = d.image;
        const Layout layout = chooseLayout(std::nullopt, image.width, image.height).layout;
        ProjectOptions ref;
        ref.precision = SumPrecision::Double;
        if (in.oracle) ref.geometry = GeometrySource::PerTexel;
        const RadianceSH reference = project(image, layout, ref).radiance;

        const ProjectOptions defaults;
        std::vector<std::function<void()>> work;
        RadianceSH defaultL;
        work.push_back([&] { (void)analyzeProbe(bytes, ProbeOptions{}); });
        work.push_back([&] { defaultL = project(image, layout, defaults).radiance; });
        ToleranceLevel levels[kEpsCount];
        for (int e = 0; e < kEpsCount; ++e) {
            work.push_back([&, e] {
                levels[e] = projectWithinTolerance(image, layout, kEpsilons[e], defaults);
            });
            work.push_back([&, e] {
                const Decoded whole = decodeImage(bytes, {});
                (void)projectWithinTolerance(whole.image, layout, kEpsilons[e], defaults);
                (void)irradianceErrors(whole.image, layout);
            });
        }
        // Fewer runs of the largest images: their pyramids take seconds.
        const int runs =
            std::uint64_t(image.width) * image.height > (1u << 22) ? std::min(allRuns, 5) : allRuns;
        const std::vector<double> ms = interleaved(runs, work);
        const double defaultError = relativeCoefficientError(defaultL, reference);
        for (int e = 0; e < kEpsCount; ++e) {
            const ToleranceLevel& t = levels[e];
            const double error = relativeCoefficientError(t.projection.radiance, reference);
            const double pyramid = ms[2 + 2 * e], request = ms[3 + 2 * e];
            const bool wins = request < ms[0];
            faster += wins;
            ++rows;
            std::printf(
                "| %s | %dx%d | %s | %.2f | %.2f | %.1e | %.0e | %d (%dx%d) | %.1e | %.2f | "
                "%.2f | %.1e | %s |\n",
                in.name.c_str(), image.width, image.height, std::string(layoutName(layout)).c_str(),
                ms[0], ms[1], defaultError, kEpsilons[e], t.level, t.width, t.height, t.estimate,
                pyramid, request, error, wins ? "**yes**" : "no");
        }
    }
    std::printf("\n%d of %d rows: the tolerance request faster than the default request.\n", faster,
                rows);
}

}  // namespace probe::bench
