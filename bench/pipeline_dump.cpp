// pipeline-dump: every number of every result, for every input and option set, as exact
// hexadecimal floats, one line per case (timings left out). Two builds of the library dump the
// same cases; `cmp` of their outputs says whether a change of the analysis pipeline kept every
// result bit for bit. Inputs: the probes of ../shared (when present) and web/probes, and
// synthetic skies with a sun in every layout, written as PFM, OpenEXR, PNG and TIFF, with and
// without NaN and negative texels.
//
//   pipeline-dump [--shared DIR] [--web DIR] > dump.txt
#include <OpenImageIO/imageio.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "pfm_writer.h"
#include "probe/error.h"
#include "probe/probe.h"
#include "sky_and_sun.h"

namespace {

namespace fs = std::filesystem;
using probe::Image;
using probe::Layout;
using probe::ProbeOptions;
using probe::ProbeResult;

std::vector<std::uint8_t> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Out {
    std::string line;
    void num(double v) {
        char buf[40];
        std::snprintf(buf, sizeof buf, " %a", v);
        line += buf;
    }
    void vec(glm::dvec3 v) { num(v.x), num(v.y), num(v.z); }
    void mat(const glm::dmat4& m) {
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) num(m[c][r]);
    }
    void text(const std::string& s) { line += " [" + s + "]"; }
};

void dumpSh(Out& o, const std::vector<glm::dvec3>& L) {
    for (const glm::dvec3& v : L) o.vec(v);
}

void dumpResult(Out& o, const ProbeResult& r) {
    o.text(std::to_string(int(r.layout.layout)) + (r.layout.guessed ? "a" : "f"));
    o.num(r.width), o.num(r.height), o.num(r.order);
    dumpSh(o, r.radiance.L);
    dumpSh(o, r.irradiance.E);
    o.mat(r.matrices.r), o.mat(r.matrices.g), o.mat(r.matrices.b);
    const probe::ProbeStats& s = r.stats;
    o.vec(s.min), o.vec(s.max), o.vec(s.mean);
    o.num(double(s.counts.negative)), o.num(double(s.counts.nonfinite));
    o.vec(s.dominantDirection), o.vec(s.peakDirection), o.num(s.peakLuminance);
    o.num(s.solidAngleSum);
    for (const probe::ErrorStat& e : s.irradianceError.byOrder) o.num(e.mean), o.num(e.max);
    o.num(s.irradianceError.normals);
    o.num(s.irradianceError.referenceWidth), o.num(s.irradianceError.referenceHeight);
    for (double f : s.windowFactors) o.num(f);
    o.num(s.windowStrength), o.num(s.minIrradianceBefore), o.num(s.minIrradianceAfter);
    o.num(r.exposure.value), o.num(r.exposure.ev), o.num(r.normalizationScale);
    if (r.sun) {
        const probe::SunReport& u = *r.sun;
        o.text("sun " + u.reason);
        o.num(u.peakLuminance), o.num(u.medianLuminance), o.num(u.threshold);
        dumpSh(o, u.residual.L);
        dumpSh(o, u.residualIrradiance.E);
        o.mat(u.residualMatrices.r), o.mat(u.residualMatrices.g), o.mat(u.residualMatrices.b);
        o.num(u.errors.shOnly.mean), o.num(u.errors.shOnly.max);
        o.num(u.errors.sunPlusResidual.mean), o.num(u.errors.sunPlusResidual.max);
        if (u.sun) {
            o.vec(u.sun->direction), o.vec(u.sun->irradiance);
            o.num(u.sun->solidAngle), o.num(u.sun->angularRadiusDeg), o.num(u.sun->texels);
        }
    }
    if (r.model) {
        const probe::ModelChoice& m = *r.model;
        o.text("model");
        o.num(m.chosen), o.num(m.met), o.num(m.normals), o.num(m.referenceFactor);
        o.num(m.referenceWidth), o.num(m.referenceHeight), o.num(m.referenceSplitBlocks);
        for (const probe::ModelCandidate& c : m.candidates) {
            o.num(c.order), o.num(c.sun), o.num(c.available);
            o.text(c.reason);
            o.vec(c.error.byChannel), o.num(c.error.worst);
        }
    }
}

struct OptionSet {
    std::string name;
    ProbeOptions options;
};

std::vector<OptionSet> optionSets() {
    std::vector<OptionSet> sets;
    auto add = [&](std::string name, const std::function<void(ProbeOptions&)>& f) {
        ProbeOptions o;
        f(o);
        sets.push_back({std::move(name), o});
    };
    add("default", [](ProbeOptions&) {});
    add("order1", [](ProbeOptions& o) { o.order = 1; });
    add("sun", [](ProbeOptions& o) { o.sun = true; });
    add("sun-order1", [](ProbeOptions& o) { o.sun = true, o.order = 1; });
    add("auto", [](ProbeOptions& o) { o.autoModel = true; });
    add("auto-0.2", [](ProbeOptions& o) { o.autoModel = true, o.maxError = 0.2; });
    add("double", [](ProbeOptions& o) { o.precision = probe::SumPrecision::Double; });
    add("sun-double",
        [](ProbeOptions& o) { o.sun = true, o.precision = probe::SumPrecision::Double; });
    add("no-error-model", [](ProbeOptions& o) { o.errorModel = false; });
    add("sun-no-error-model", [](ProbeOptions& o) { o.sun = true, o.errorModel = false; });
    add("frame-rotate-window", [](ProbeOptions& o) {
        o.frame = probe::Frame::Paper, o.rotateDegrees = 33.0, o.window = probe::Window::Hann;
        o.normalize = true, o.exposureStatistic = probe::ExposureStatistic::P95;
    });
    add("one-thread", [](ProbeOptions& o) { o.decode.threads = 1; });
    add("zero-clamp", [](ProbeOptions& o) {
        o.decode.nonfinite = probe::NonFinitePolicy::Zero;
        o.decode.negative = probe::NegativePolicy::Clamp;
    });
    add("zero-clamp-sun", [](ProbeOptions& o) {
        o.decode.nonfinite = probe::NonFinitePolicy::Zero;
        o.decode.negative = probe::NegativePolicy::Clamp;
        o.sun = true;
    });
    add("equirect-forced", [](ProbeOptions& o) { o.layout = Layout::Equirect; });
    return sets;
}

void emit(const std::string& name, const std::function<ProbeResult()>& run) {
    Out o;
    o.line = name;
    try {
        dumpResult(o, run());
    } catch (const probe::Error& e) {
        o.text(std::string("error ") + e.what());
    }
    std::fwrite(o.line.data(), 1, o.line.size(), stdout);
    std::fputc('\n', stdout);
}

// The synthetic probes: sky + sun in each layout, and a dirty copy (NaN, -Inf, negatives).
struct Synthetic {
    std::string name;
    Image image;
};

std::vector<Synthetic> synthetic() {
    struct Shape {
        const char* name;
        Layout layout;
        int w, h;
    };
    const Shape shapes[] = {
        {"equirect256", Layout::Equirect, 256, 128}, {"equirect64", Layout::Equirect, 64, 32},
        {"angular128", Layout::Angular, 128, 128},   {"mirrorball96", Layout::MirrorBall, 96, 96},
        {"cross192", Layout::Cross, 192, 144},       {"strip96", Layout::Strip, 96, 16},
        {"equirect-odd", Layout::Equirect, 202, 101}};
    std::vector<Synthetic> out;
    for (const Shape& s : shapes) {
        Image im = probe_test::renderSky(s.layout, s.w, s.h);
        probe_test::addSun(im, s.layout, probe_test::standardSun(), 16);
        out.push_back({s.name, im});
        Image dirty = im;
        dirty.texel(s.w / 3, s.h / 2)[0] = std::nanf("");
        dirty.texel(s.w / 2, s.h / 3)[1] = -INFINITY;
        dirty.texel(s.w / 4, s.h / 4)[2] = -0.5f;
        dirty.texel(s.w / 5, s.h / 5)[0] = -0.0f;
        out.push_back({std::string(s.name) + "-dirty", dirty});
    }
    return out;
}

bool writeOiio(const fs::path& path, const Image& im, OIIO::TypeDesc type) {
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) return false;
    OIIO::ImageSpec spec(im.width, im.height, 3, type);
    if (!out->open(path.string(), spec)) return false;
    const bool ok = out->write_image(OIIO::TypeDesc::FLOAT, im.rgb.data());
    out->close();
    return ok;
}

}  // namespace

int main(int argc, char** argv) {
    fs::path shared = "../shared/probes", web = "web/probes";
    for (int i = 1; i + 1 < argc; ++i) {
        if (std::string(argv[i]) == "--shared") shared = argv[++i];
        if (std::string(argv[i]) == "--web") web = argv[++i];
    }
    const std::vector<OptionSet> sets = optionSets();
    std::vector<fs::path> files;
    for (const fs::path& dir : {shared / "polyhaven", shared / "probulator", shared / "synthetic",
                                shared / "debevec", web})
        if (fs::is_directory(dir))
            for (const auto& e : fs::directory_iterator(dir))
                if (e.is_regular_file() && e.path().extension() != ".md" &&
                    e.path().extension() != ".json")
                    files.push_back(e.path());
    std::sort(files.begin(), files.end());

    const fs::path tmp = fs::temp_directory_path() / "pipeline-dump";
    fs::create_directories(tmp);
    for (const Synthetic& s : synthetic()) {
        probe_bench::writePfm((tmp / (s.name + ".pfm")).string(), s.image);
        if (writeOiio(tmp / (s.name + ".exr"), s.image, OIIO::TypeDesc::FLOAT))
            files.push_back(tmp / (s.name + ".exr"));
        if (writeOiio(tmp / (s.name + "-half.exr"), s.image, OIIO::TypeDesc::HALF))
            files.push_back(tmp / (s.name + "-half.exr"));
        if (writeOiio(tmp / (s.name + ".tif"), s.image, OIIO::TypeDesc::FLOAT))
            files.push_back(tmp / (s.name + ".tif"));
        if (writeOiio(tmp / (s.name + ".png"), s.image, OIIO::TypeDesc::UINT16))
            files.push_back(tmp / (s.name + ".png"));
        files.push_back(tmp / (s.name + ".pfm"));
    }

    for (const fs::path& f : files) {
        const std::vector<std::uint8_t> bytes = readBytes(f);
        for (const OptionSet& set : sets) {
            ProbeOptions o = set.options;
            if (f.extension() == ".float") o.decode.raw = probe::RawFloat::BigEndian;
            emit(f.filename().string() + " " + set.name,
                 [&] { return probe::analyzeProbe(bytes, o); });
        }
    }
    for (const Synthetic& s : synthetic())
        for (const OptionSet& set : sets)
            emit("image:" + s.name + " " + set.name,
                 [&] { return probe::analyzeImage(s.image, set.options); });
    for (const char* cube : {"grace_cube", "rnl_cube", "stpeters_cube"}) {
        const fs::path dir = shared / "debevec" / cube;
        if (!fs::is_directory(dir)) continue;
        std::array<std::vector<std::uint8_t>, 6> faces;
        const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
        for (int k = 0; k < 6; ++k) faces[k] = readBytes(dir / (std::string(names[k]) + ".exr"));
        const std::array<std::span<const std::uint8_t>, 6> spans = {faces[0], faces[1], faces[2],
                                                                    faces[3], faces[4], faces[5]};
        for (const OptionSet& set : sets)
            emit(std::string("faces:") + cube + " " + set.name,
                 [&] { return probe::analyzeFaces(spans, set.options); });
    }
    return 0;
}
