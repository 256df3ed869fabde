// peers-bench: the C++ side of bench/peers (bench/peers/README.md):
//
//   peers-bench probes DIR [--sizes 1024,2048,4096] [--face N] [--cube-from DIR6]
//       writes the synthetic probes band_W.hdr and sun_W.hdr (equirect W x W/2), the
//       band-limited cube faces band_faces_N/{px,nx,py,ny,pz,nz}.hdr, the six faces of
//       DIR6/{px..nz}.exr re-encoded as cube_faces/{px..nz}.hdr, and exact.json (their exact
//       coefficients, paper frame).
//   peers-bench reference FILE | --faces PX NX PY NY PZ NZ
//       the slow double-precision oracle (tests/core/support/reference.h: its own geometry and
//       textbook basis, each texel's integral of the basis: exact for the image as pixels) on
//       the image as our decoder reads it.
//   peers-bench time RUNS FILE | --faces PX NX PY NY PZ NZ
//       our library from file bytes in memory (analyzeProbe/analyzeFaces) at its defaults and
//       at its fastest setting (no error model), and the per-pixel trig loop
//       (seed_loop.h) after our decoder: every run's end-to-end and projection-only times
//       and the coefficients (paper frame), after one warm-up run.
// Output: JSON on stdout.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "peer_probes.h"
#include "probe/decode.h"
#include "probe/probe.h"
#include "probe/sh.h"
#include "reference.h"
#include "rgbe_writer.h"
#include "seed_loop.h"
#include "timing.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using probe::Layout;
using probe::bench::Clock;
using probe::bench::msSince;

const std::array<const char*, 6> kFaceNames = {"px", "nx", "py", "ny", "pz", "nz"};

json toJson(const std::vector<glm::dvec3>& L) {
    json out = json::array();
    for (const glm::dvec3& c : L) out.push_back({c.x, c.y, c.z});
    return out;
}

json toJson(const std::vector<double>& flat) {
    json out = json::array();
    for (std::size_t k = 0; k + 2 < flat.size(); k += 3)
        out.push_back({flat[k], flat[k + 1], flat[k + 2]});
    return out;
}

// ---- probes

probe::Image faceOf(const probe::Image& strip, int face) {
    const int n = strip.height;
    probe::Image out(n, n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) std::copy_n(strip.texel(face * n + x, y), 3, out.texel(x, y));
    return out;
}

int probesMain(const std::vector<std::string>& args) {
    if (args.empty()) throw std::invalid_argument("probes needs DIR");
    const fs::path dir = args[0];
    std::vector<int> sizes = {1024, 2048, 4096};
    int face = 128;
    std::string cubeFrom;
    for (std::size_t i = 1; i + 1 < args.size(); i += 2) {
        if (args[i] == "--sizes") {
            sizes.clear();
            std::stringstream ss(args[i + 1]);
            for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::stoi(s));
        } else if (args[i] == "--face") {
            face = std::stoi(args[i + 1]);
        } else if (args[i] == "--cube-from") {
            cubeFrom = args[i + 1];
        } else {
            throw std::invalid_argument("unknown option " + args[i]);
        }
    }
    fs::create_directories(dir);
    const probe_bench::Sun sun = probe_bench::standardSun();
    json exact;
    exact["band"] = toJson(probe_bench::bandLimitedCoefficients());
    exact["sun"] = toJson(probe_bench::sunCoefficients(sun));
    for (int w : sizes) {
        probe_bench::writeRgbe((dir / ("band_" + std::to_string(w) + ".hdr")).string(),
                               probe_bench::bandLimitedImage(Layout::Equirect, w, w / 2));
        probe_bench::writeRgbe((dir / ("sun_" + std::to_string(w) + ".hdr")).string(),
                               probe_bench::sunImage(w, w / 2, sun));
    }
    // The small probes, where the centre of a texel is a poor stand-in for the texel: a 64x32
    // sky + sun and 16x16 band-limited faces (their reference: the oracle on the pixels).
    probe_bench::writeRgbe((dir / "sun_64.hdr").string(), probe_bench::sunImage(64, 32, sun));
    const fs::path smallFaces = dir / "band_faces_16";
    fs::create_directories(smallFaces);
    const probe::Image smallStrip = probe_bench::bandLimitedImage(Layout::Strip, 6 * 16, 16);
    for (int f = 0; f < 6; ++f)
        probe_bench::writeRgbe(
            (smallFaces / (std::string(kFaceNames[std::size_t(f)]) + ".hdr")).string(),
            faceOf(smallStrip, f));
    const fs::path bandFaces = dir / ("band_faces_" + std::to_string(face));
    fs::create_directories(bandFaces);
    const probe::Image strip = probe_bench::bandLimitedImage(Layout::Strip, 6 * face, face);
    for (int f = 0; f < 6; ++f)
        probe_bench::writeRgbe(
            (bandFaces / (std::string(kFaceNames[std::size_t(f)]) + ".hdr")).string(),
            faceOf(strip, f));
    if (!cubeFrom.empty()) {
        const fs::path cube = dir / "cube_faces";
        fs::create_directories(cube);
        for (const char* name : kFaceNames) {
            const auto bytes = probe_test::readFileBytes(
                (fs::path(cubeFrom) / (std::string(name) + ".exr")).string());
            const probe::Decoded d = probe::decodeImage(bytes, {});
            probe_bench::writeRgbe((cube / (std::string(name) + ".hdr")).string(), d.image);
        }
    }
    std::cout << exact.dump() << "\n";
    std::ofstream(dir / "exact.json") << exact.dump(1) << "\n";
    return 0;
}

// ---- inputs

struct Input {
    bool faces = false;
    std::vector<std::vector<std::uint8_t>> files;  // one, or six faces px..nz
};

Input readInput(const std::vector<std::string>& args, std::size_t first) {
    Input in;
    if (first < args.size() && args[first] == "--faces") {
        in.faces = true;
        ++first;
        if (args.size() - first != 6) throw std::invalid_argument("--faces needs six files");
    } else if (args.size() - first != 1) {
        throw std::invalid_argument("needs one FILE or --faces PX NX PY NY PZ NZ");
    }
    for (std::size_t i = first; i < args.size(); ++i)
        in.files.push_back(probe_test::readFileBytes(args[i]));
    return in;
}

// Our decoder's image and layout (faces assembled into a strip).
std::pair<probe::Image, Layout> decodeInput(const Input& in) {
    if (!in.faces) {
        probe::Decoded d = probe::decodeImage(in.files[0], {});
        const probe::LayoutChoice lc =
            probe::chooseLayout(std::nullopt, d.image.width, d.image.height);
        return {std::move(d.image), lc.layout};
    }
    std::array<probe::Image, 6> faces;
    std::array<const probe::Image*, 6> pointers{};
    for (std::size_t i = 0; i < 6; ++i) {
        faces[i] = probe::decodeImage(in.files[i], {}).image;
        pointers[i] = &faces[i];
    }
    return {probe::assembleFaces(pointers), Layout::Faces};
}

// ---- reference

int referenceMain(const std::vector<std::string>& args) {
    const Input in = readInput(args, 0);
    const auto [image, layout] = decodeInput(in);
    std::vector<glm::dvec3> L(9, glm::dvec3(0.0));
    double solidAngle = 0.0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const std::vector<double> Y =
                probe_test::referenceTexelBasis(layout, image.width, image.height, x, y, 2);
            if (Y.empty()) continue;
            const float* p = image.texel(x, y);
            const glm::dvec3 radiance(p[0], p[1], p[2]);
            for (std::size_t k = 0; k < 9; ++k) L[k] += radiance * Y[k];
            solidAngle += Y[0] * 2.0 * std::sqrt(std::numbers::pi);  // Y00 = 1/(2 sqrt(pi))
        }
    json out;
    out["L"] = toJson(L);
    out["solid_angle"] = solidAngle;
    out["width"] = image.width;
    out["height"] = image.height;
    std::cout << out.dump() << "\n";
    return 0;
}

// ---- time

struct Variant {
    std::vector<double> endToEnd, projection;
    json L;
};

json toJson(const Variant& v) {
    return {{"e2e_ms", v.endToEnd}, {"proj_ms", v.projection}, {"L", v.L}};
}

probe::ProbeResult analyze(const Input& in, const probe::ProbeOptions& o) {
    if (!in.faces) return probe::analyzeProbe(in.files[0], o);
    std::array<std::span<const std::uint8_t>, 6> faces;
    for (std::size_t i = 0; i < 6; ++i) faces[i] = in.files[i];
    return probe::analyzeFaces(faces, o);
}

Variant timeLibrary(const Input& in, const probe::ProbeOptions& o, int runs) {
    Variant v;
    probe::ProbeResult r = analyze(in, o);  // warm-up: the layout's tables are built once
    for (int i = 0; i < runs; ++i) {
        const auto t0 = Clock::now();
        r = analyze(in, o);
        v.endToEnd.push_back(msSince(t0));
        v.projection.push_back(r.timings.projectMs);
    }
    v.L = toJson(r.radiance.L);
    return v;
}

Variant timeSeed(const Input& in, int runs) {
    Variant v;
    std::vector<double> L;
    for (int i = 0; i <= runs; ++i) {  // run 0 is the warm-up
        const auto t0 = Clock::now();
        const auto [image, layout] = decodeInput(in);
        const auto t1 = Clock::now();
        L = probe_bench::seedTrigLoop(image, layout);
        if (i == 0) continue;
        v.endToEnd.push_back(msSince(t0));
        v.projection.push_back(msSince(t1));
    }
    v.L = toJson(L);
    return v;
}

int timeMain(const std::vector<std::string>& args) {
    if (args.empty()) throw std::invalid_argument("time needs RUNS");
    const int runs = std::max(1, std::stoi(args[0]));
    const Input in = readInput(args, 1);
    probe::ProbeOptions defaults;
    defaults.frame = probe::Frame::Paper;
    probe::ProbeOptions fastest = defaults;
    fastest.errorModel = false;
    json out;
    out["lib_default"] = toJson(timeLibrary(in, defaults, runs));
    out["lib_fastest"] = toJson(timeLibrary(in, fastest, runs));
    out["seed"] = toJson(timeSeed(in, runs));
    std::cout << out.dump() << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> all(argv + 1, argv + argc);
    if (all.empty()) {
        std::fprintf(stderr,
                     "usage: peers-bench probes DIR [...] | reference INPUT | time RUNS INPUT\n");
        return 2;
    }
    const std::vector<std::string> args(all.begin() + 1, all.end());
    try {
        if (all[0] == "probes") return probesMain(args);
        if (all[0] == "reference") return referenceMain(args);
        if (all[0] == "time") return timeMain(args);
        std::fprintf(stderr, "peers-bench: unknown command %s\n", all[0].c_str());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "peers-bench: %s\n", e.what());
        return 3;
    }
}
