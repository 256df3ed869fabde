// decode-bench: bytes in to document out, per format, in stages (decode, project, derive,
// hash, store, json), our Radiance and OpenEXR readers against OpenImageIO's in the same run;
// the Radiance decode alone against OpenImageIO, stb_image (when built with libstb-dev) and a
// plain single-threaded RLE + RGBE loop; and the OpenEXR decode alone against OpenImageIO.
// Each input also with sun=1, precision=double (double lanes in the projection) and
// model=auto&max_error=0.05, interleaved with the default, and their ratios to it. Medians of
// --runs runs (default 15).
//
// Inputs: the 1k Poly Haven HDR from the shared probes; the others made from it at run time
// with oiiotool (2k PIZ and 1k DWAB half-float OpenEXR, 1k 16-bit PNG) and written here (PFM).
//   decode-bench [--probe FILE.hdr] [--runs N] [--tmp DIR]
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "machine.h"
#include "pfm_writer.h"
#include "probe/document.h"
#include "probe/probe.h"
#include "timing.h"

#ifdef PROBE_HAVE_STB
#include <stb/stb_image.h>
#endif

namespace {

using probe::bench::Clock;
using probe::bench::median;
using probe::bench::msSince;
using Bytes = std::vector<std::uint8_t>;

// The 1-minute load average (other work on the machine skews every figure).
double loadAverage() {
    double load[1] = {0.0};
    return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

Bytes readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(in)), {});
}

// ---------------------------------------------------------------- end to end

struct Stages {
    std::vector<double> decode, project, derive, hash, store, json, total;
};

// One upload as the server handles it: SHA-256 of the body (the id), analysis, the JSON
// document, and the store (body and document written to files, as the disk store does).
void endToEnd(const Bytes& body, const probe::ProbeOptions& options, const std::string& dir,
              Stages& s) {
    const auto t0 = Clock::now();
    auto t = Clock::now();
    const std::string id =
        probe::sha256Hex(std::string_view(reinterpret_cast<const char*>(body.data()), body.size()));
    s.hash.push_back(msSince(t));
    const probe::ProbeResult r = probe::analyzeProbe(body, options);
    t = Clock::now();
    const std::string json = probe::probeDocument(r, id).dump();
    s.json.push_back(msSince(t));
    t = Clock::now();
    {
        std::ofstream b(dir + "/" + id + ".bytes", std::ios::binary);
        b.write(reinterpret_cast<const char*>(body.data()), std::streamsize(body.size()));
        std::ofstream j(dir + "/" + id + ".json", std::ios::binary);
        j.write(json.data(), std::streamsize(json.size()));
    }
    s.store.push_back(msSince(t));
    s.total.push_back(msSince(t0));
    s.decode.push_back(r.timings.decodeMs);
    s.project.push_back(r.timings.projectMs);
    s.derive.push_back(r.timings.deriveMs);
}

void printRow(const std::string& name, std::size_t bytes, const Stages& s) {
    std::printf("| %s | %.2f MB | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | **%.2f** |\n",
                name.c_str(), double(bytes) / 1e6, median(s.decode), median(s.project),
                median(s.derive), median(s.hash), median(s.store), median(s.json), median(s.total));
}

// ---------------------------------------------------------------- Radiance decode alone

// The plain reference loop: header skipped by its blank line and resolution
// line, then new-style RLE scanlines expanded to planes and converted, single-threaded.
bool plainRadiance(const Bytes& b, int w, int h, std::vector<float>& out) {
    std::size_t at = 0;
    int newlines = 0;
    for (; at + 1 < b.size() && newlines < 1; ++at)
        if (b[at] == '\n' && b[at + 1] == '\n') newlines = 1;
    at += 1;
    while (at < b.size() && b[at] != '\n') ++at;
    ++at;
    out.resize(std::size_t(w) * h * 3);
    std::vector<std::uint8_t> planes(std::size_t(4) * w);
    for (int y = 0; y < h; ++y) {
        if (at + 4 > b.size() || b[at] != 2 || b[at + 1] != 2) return false;
        at += 4;
        for (int c = 0; c < 4; ++c)
            for (int x = 0; x < w;) {
                int n = b[at++];
                if (n > 128) {
                    n -= 128;
                    std::memset(&planes[std::size_t(c) * w + x], b[at++], std::size_t(n));
                } else {
                    std::memcpy(&planes[std::size_t(c) * w + x], &b[at], std::size_t(n));
                    at += std::size_t(n);
                }
                x += n;
            }
        float* row = &out[std::size_t(y) * w * 3];
        for (int x = 0; x < w; ++x) {
            const int e = planes[std::size_t(3) * w + x];
            const float f = e ? std::ldexp(1.0f, e - 136) : 0.0f;
            for (int c = 0; c < 3; ++c) row[3 * x + c] = float(planes[std::size_t(c) * w + x]) * f;
        }
    }
    return true;
}

void radianceDecodeAlone(const Bytes& hdr, int runs) {
    probe::DecodeOptions ours1, ours, oiio;
    ours1.threads = 1;
    oiio.radiance = probe::RadianceReader::OpenImageIO;
    const probe::Decoded want = probe::decodeImage(hdr, oiio);
    const int w = want.image.width, h = want.image.height;
    std::vector<float> plain;
    struct Row {
        Row(std::string n, std::function<const float*()> f)
            : name(std::move(n)), run(std::move(f)) {}
        std::string name;
        std::function<const float*()> run;
        std::vector<double> ms;
        bool same = false;
    };
    probe::Decoded keep;
    std::vector<Row> rows;
    rows.emplace_back("plain RLE + RGBE loop, 1 thread (reference)", [&] {
        plainRadiance(hdr, w, h, plain);
        return plain.data();
    });
    rows.emplace_back("ours, decodeImage, 1 thread", [&] {
        keep = probe::decodeImage(hdr, ours1);
        return keep.image.rgb.data();
    });
    rows.emplace_back("ours, decodeImage, all threads", [&] {
        keep = probe::decodeImage(hdr, ours);
        return keep.image.rgb.data();
    });
#ifdef PROBE_HAVE_STB
    std::vector<float> stb;
    rows.emplace_back("stb_image stbi_loadf_from_memory, 1 thread", [&] {
        int sw = 0, sh = 0, sc = 0;
        float* p = stbi_loadf_from_memory(hdr.data(), int(hdr.size()), &sw, &sh, &sc, 3);
        stb.assign(p, p + std::size_t(sw) * sh * 3);
        stbi_image_free(p);
        return stb.data();
    });
#endif
    rows.emplace_back("OpenImageIO read_image (today's path)", [&] {
        keep = probe::decodeImage(hdr, oiio);
        return keep.image.rgb.data();
    });
    for (int i = 0; i < runs; ++i)
        for (Row& r : rows) {  // interleaved, so that load on the machine hits all alike
            const auto t0 = Clock::now();
            const float* p = r.run();
            r.ms.push_back(msSince(t0));
            r.same = std::memcmp(p, want.image.rgb.data(), want.image.rgb.size() * 4) == 0;
        }
    const double ref = median(rows[0].ms);
    std::printf("\n## Radiance decode alone (%dx%d, %.2f MB, warm, from memory)\n\n", w, h,
                double(hdr.size()) / 1e6);
    std::printf(
        "| decoder | median ms | vs plain loop | floats = OpenImageIO's |\n|---|---|---|---|\n");
    for (const Row& r : rows)
        std::printf("| %s | %.2f | %.2fx | %s |\n", r.name.c_str(), median(r.ms),
                    median(r.ms) / ref, r.same ? "bit-identical" : "DIFFERENT");
#ifndef PROBE_HAVE_STB
    std::printf("\n(stb_image not measured: built without libstb-dev)\n");
#endif
}

// ---------------------------------------------------------------- OpenEXR decode alone

// decodeImage of an OpenEXR file through our reader (1 thread, all threads) and through
// OpenImageIO's read_image (today's path), interleaved; the floats compared with OpenImageIO's.
void openExrDecodeAlone(const std::string& name, const Bytes& exr, int runs) {
    probe::DecodeOptions ours1, ours, oiio;
    ours1.threads = 1;
    oiio.openexr = probe::OpenExrReader::OpenImageIO;
    const probe::Decoded want = probe::decodeImage(exr, oiio);
    struct Row {
        std::string name;
        probe::DecodeOptions options;
        std::vector<double> ms;
        bool same = true;
    };
    std::vector<Row> rows = {{"ours (OpenEXR's library by row blocks), 1 thread", ours1, {}},
                             {"ours, all threads", ours, {}},
                             {"OpenImageIO read_image (baseline)", oiio, {}}};
    for (int i = 0; i <= runs; ++i)
        for (Row& r : rows) {  // interleaved; run 0 is a warm-up
            const auto t0 = Clock::now();
            const probe::Decoded d = probe::decodeImage(exr, r.options);
            const double ms = msSince(t0);
            if (i > 0) r.ms.push_back(ms);
            r.same = r.same && d.image.rgb.size() == want.image.rgb.size() &&
                     std::memcmp(d.image.rgb.data(), want.image.rgb.data(),
                                 want.image.rgb.size() * 4) == 0;
        }
    const double ref = median(rows.back().ms);
    std::printf("\n## %s decode alone (%dx%d, %.2f MB, warm, from memory, decodeImage)\n\n",
                name.c_str(), want.image.width, want.image.height, double(exr.size()) / 1e6);
    std::printf(
        "| decoder | median ms | vs OpenImageIO | floats = OpenImageIO's |\n|---|---|---|---|\n");
    for (const Row& r : rows)
        std::printf("| %s | %.2f | %.2fx | %s |\n", r.name.c_str(), median(r.ms),
                    median(r.ms) / ref, r.same ? "bit-identical" : "DIFFERENT");
}

// ---------------------------------------------------------------- inputs

bool run(const std::string& command) {
    return std::system((command + " > /dev/null 2>&1").c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::string probe = std::string(PROBE_SHARED_DIR) + "/probes/polyhaven/venice_sunset_1k.hdr";
    std::string tmp = (std::filesystem::temp_directory_path() / "decode-bench").string();
    int runs = 15;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--probe" && i + 1 < argc)
            probe = argv[++i];
        else if (a == "--runs" && i + 1 < argc)
            runs = std::max(1, std::atoi(argv[++i]));
        else if (a == "--tmp" && i + 1 < argc)
            tmp = argv[++i];
        else {
            std::fprintf(stderr, "usage: decode-bench [--probe FILE.hdr] [--runs N] [--tmp DIR]\n");
            return 2;
        }
    }
    const Bytes hdr = readFile(probe);
    if (hdr.empty()) {
        std::fprintf(stderr, "decode-bench: cannot read %s (the shared probes)\n", probe.c_str());
        return 1;
    }
    std::filesystem::create_directories(tmp + "/store");
    const std::string q = "'" + probe + "'";
    struct Input {
        std::string name, path;
        bool made;
    };
    std::vector<Input> inputs = {
        {"1k Radiance HDR (RLE)", probe, true},
        {"2k OpenEXR, half, PIZ", tmp + "/piz2k.exr",
         run("oiiotool " + q + " --resize 2048x1024 -d half --compression piz -o " + tmp +
             "/piz2k.exr")},
        {"1k OpenEXR, half, DWAB", tmp + "/dwab1k.exr",
         run("oiiotool " + q + " -d half --compression dwab -o " + tmp + "/dwab1k.exr")},
        {"1k PFM", tmp + "/probe.pfm", true},
        {"1k PNG, 16-bit", tmp + "/png16.png",
         run("oiiotool " + q + " --colorconvert linear sRGB -d uint16 -o " + tmp + "/png16.png")},
    };
    {
        probe::DecodeOptions o;
        probe_bench::writePfm(tmp + "/probe.pfm", probe::decodeImage(hdr, o).image);
    }

    std::printf(
        "# decode-bench\n\nMachine: %s, %u hardware threads. Build: %s. Medians of %d "
        "runs, warm (the first run of each input is not counted), in one process; the "
        "OpenImageIO rows run interleaved with ours. Load average (1 min) at the start: "
        "%.2f.\n",
        probe::bench::cpuModel().c_str(), std::thread::hardware_concurrency(),
#ifdef NDEBUG
        "release",
#else
        "debug",
#endif
        runs, loadAverage());
    std::printf(
        "\n## Bytes in to document out (ms)\n\n"
        "| input | bytes | decode | project | derive | hash | store | json | total |\n"
        "|---|---|---|---|---|---|---|---|---|\n");
    struct Ratio {
        std::string name;
        double project, total;  // precision=double
        double sun, autoModel;  // total
    };
    std::vector<Ratio> ratios;
    for (const Input& in : inputs) {
        if (!in.made) {
            std::printf("| %s | not made (oiiotool failed) | | | | | | | |\n", in.name.c_str());
            continue;
        }
        const Bytes body = readFile(in.path);
        probe::ProbeOptions ours, oiio, precise, sun, autoModel;
        precise.precision = probe::SumPrecision::Double;
        sun.sun = true;
        autoModel.autoModel = true;
        autoModel.maxError = 0.05;
        oiio.decode.radiance = probe::RadianceReader::OpenImageIO;
        oiio.decode.openexr = probe::OpenExrReader::OpenImageIO;
        // Radiance and OpenEXR have readers of ours: OpenImageIO's path is the baseline.
        const bool baseline = in.path.ends_with(".hdr") || in.path.ends_with(".exr");
        Stages a, b, d, u, m;
        const auto once = [&] {
            endToEnd(body, ours, tmp + "/store", a);
            if (baseline) endToEnd(body, oiio, tmp + "/store", b);
            endToEnd(body, precise, tmp + "/store", d);
            endToEnd(body, sun, tmp + "/store", u);
            endToEnd(body, autoModel, tmp + "/store", m);
        };
        once();  // warm-up
        a = {}, b = {}, d = {}, u = {}, m = {};
        for (int i = 0; i < runs; ++i) once();
        printRow(in.name + (baseline ? ", ours (fused)" : ""), body.size(), a);
        if (baseline) printRow(in.name + ", OpenImageIO (baseline)", body.size(), b);
        printRow(in.name + ", sun=1", body.size(), u);
        printRow(in.name + ", precision=double", body.size(), d);
        printRow(in.name + ", model=auto&max_error=0.05", body.size(), m);
        ratios.push_back({in.name, median(d.project) / median(a.project),
                          median(d.total) / median(a.total), median(u.total) / median(a.total),
                          median(m.total) / median(a.total)});
    }
    std::printf(
        "\n| input | sun=1 / default: total | precision=double / default: project | total | "
        "model=auto / default: total |\n|---|---|---|---|---|\n");
    for (const Ratio& r : ratios)
        std::printf("| %s | %.2fx | %.2fx | %.2fx | %.2fx |\n", r.name.c_str(), r.sun, r.project,
                    r.total, r.autoModel);
    std::printf(
        "\ndecode, project, derive: the document's timings_ms (for the fused Radiance and "
        "OpenEXR paths, the fused wall time shared out by each stage's CPU time); hash: SHA-256 "
        "of the body; store: body and document written to files; json: the document "
        "serialised; total: wall time of all of it.\n");
    radianceDecodeAlone(hdr, runs);
    for (const Input& in : inputs)
        if (in.made && in.path.ends_with(".exr"))
            openExrDecodeAlone(in.name, readFile(in.path), runs);
    std::printf("\nLoad average (1 min) at the end: %.2f.\n", loadAverage());
    return 0;
}
