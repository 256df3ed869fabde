// probe-sh: prints the probe document of one probe file (or six cube faces) as JSON.
// Exit codes: 0 success, 2 usage error, 3 input unreadable or rejected; reasons on stderr.
#include <algorithm>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "probe/document.h"
#include "probe/error.h"
#include "probe/exports_format.h"
#include "probe/params.h"
#include "probe/render/probe_preview.h"
#include "probe/render/renderer.h"

#include "analysis.h"
#include "batch.h"
#include "inputs.h"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitRejected = 3;

constexpr const char* kHelp = R"(usage: probe-sh [options] FILE
       probe-sh --layout faces [options] PX NX PY NY PZ NZ
       probe-sh [options] FILE|DIR|- ...

Projects a light probe onto the Ramamoorthi-Hanrahan SH basis and prints the probe
document (coefficients, irradiance, the matrices M with E(n) = n^T M n, stats, timings).
One FILE (or - for the bytes on standard input): its document. Several, or a directory
(its images, sorted; a directory of six faces px nx py ny pz nz is one probe): one JSON
line per probe on stdout in input order, with its `input`, or {"input", "error": {code,
message}} for one that failed (the others go on); a summary line on stderr.

options:
  --layout L       auto|equirect|angular|mirrorball|cross|strip|faces   (default auto:
                   2:1 equirect, 1:1 angular, 4:3/3:4 cross, 6:1/1:6 strip)
  --order N        1|2                          (default 2)
  --frame F        threejs|paper                (default threejs)
  --nonfinite P    reject|zero                  (default reject)
  --negative P     keep|clamp                   (default keep)
  --encoding E     auto|float-be|float-le       (default auto; a FILE ending in .float is
                   read as Debevec's raw big-endian float unless told otherwise)
  --auto-exposure S  mean|p95|max: the statistic of E(n)/pi over the sphere that the
                   document's exposure.ev maps to --exposure-target (default mean)
  --exposure-target T  (default 0.18, middle grey)
  --normalize 0|1  scale the coefficients by that exposure (default 0)
  --window W       none|hann|lanczos|dering     (default none; dering: the mildest window
                   with E(n) >= 0 everywhere)
  --rotate DEG     turn the environment about +Y of the frame by DEG in [-360, 360]
                   (three.js makeRotationY; exact on the coefficients; default 0)
  --sun 0|1        1: the dominant light as a directional light (document `sun`, exports)
                   beside the residual SH of the rest (document `residual`; default 0)
  --precision P    float|double: the projection's sums in float lanes flushed to double
                   per row (default; ~1e-7 of the largest coefficient) or in double lanes
                   throughout (~1e-12; slower; the document then says "precision": "double")
  --model M        fixed|auto: auto answers with the smallest of order 1, order 2 and
                   order 2 + sun whose irradiance error over the sphere (worst channel,
                   relative to the mean) is within --max-error, and says which and each
                   one's error (document `model`); --order and --sun are then not given
                   (default fixed: the --order and --sun given)
  --max-error E    with --model auto: the error allowed, in (0, 1] (default 0.05)
  --format F       json|threejs|unity|gltf|glsl|filament (default json: the document; the others
                   print that export instead, see docs/exports.md)
  --max-pixels N   refuse images with more pixels (default 134217728)
  --preview OUT.png  also render the preview image of GET /v1/probes/{id}/preview.png
                   (headless EGL), with its options:
    --size N (256, up to 2048)  --exposure EV|auto (auto)  --tonemap none|aces (none)
    --background 0|1 (0)  --light x,y,z|off  --intensity I|r,g,b  --specular S|r,g,b
    --hardness H  --ambient A|r,g,b  --env-strength S   (the point light is off by default)
  --output DIR     many probes: write each one's output to DIR/<name>.json (.threejs.json,
                   .unity.json, .gltf, .glsl) instead of stdout, which keeps the error lines
  --jobs N         probes analysed at once (default: the number of cores)
  --quiet          no progress bar (shown on a terminal) and no summary line
  --help           this text

exit status: 0 success, 2 usage error, 3 an input unreadable or rejected (any of them).
)";

struct Usage {
    std::string message;
};

struct Options {
    probe::KeyValues params;
    probe::KeyValues previewParams;
    std::string previewPath;
    std::vector<std::string> files;
    unsigned long long maxPixels = 0;
    bool help = false;
    probe::cli::BatchOptions batch;
};

unsigned long long positive(const std::string& flag, const std::string& value) {
    try {
        std::size_t used = 0;
        const unsigned long long n = std::stoull(value, &used);
        if (used == value.size() && n > 0 && value[0] != '-') return n;
    } catch (...) {
    }
    throw Usage{"--" + flag + " needs a positive integer, not " + value};
}

Options parseArguments(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            o.help = true;
            continue;
        }
        if (arg == "--quiet" || arg == "-q") {
            o.batch.quiet = true;
            continue;
        }
        if (arg.rfind("--", 0) != 0 || arg == "--") {
            o.files.push_back(arg);
            continue;
        }
        std::string name = arg.substr(2), value;
        if (auto eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
        } else {
            if (i + 1 >= argc) throw Usage{"option --" + name + " needs a value"};
            value = argv[++i];
        }
        std::string key = name;  // --auto-exposure is the parameter auto_exposure
        std::replace(key.begin(), key.end(), '-', '_');
        if (probe::isParamKey(key)) {
            o.params.emplace_back(key, value);
        } else if (probe::render::isPreviewParamKey(key)) {
            o.previewParams.emplace_back(key, value);
        } else if (name == "preview") {
            o.previewPath = value;
        } else if (name == "max-pixels") {
            o.maxPixels = positive(name, value);
        } else if (name == "output") {
            o.batch.outputDir = value;
        } else if (name == "jobs") {
            o.batch.threads = unsigned(std::min<unsigned long long>(positive(name, value), 256));
        } else {
            throw Usage{"unknown option --" + name + " (see --help)"};
        }
    }
    return o;
}

bool encodingGiven(const Options& o) {
    return std::any_of(o.params.begin(), o.params.end(),
                       [](const auto& kv) { return kv.first == "encoding"; });
}

// The same image as GET /v1/probes/{id}/preview.png with the same parameters.
void writePreview(const Options& o, const probe::render::PreviewParams& preview,
                  const probe::RequestParams& params, probe::cli::Analysis& a) {
    namespace render = probe::render;
    const auto renderer = render::Renderer::create(1);
    if (!renderer->available())
        throw probe::Error(probe::ErrorKind::Internal, "renderer_unavailable",
                           "no EGL renderer for --preview: " + renderer->unavailableReason());
    std::shared_ptr<const probe::Image> environment;
    const probe::Layout layout = a.result.layout.layout;
    if (preview.background) {
        if (a.parts.empty()) a.parts.push_back(probe::cli::readFile(o.files[0]));
        const std::vector<std::string_view> views(a.parts.begin(), a.parts.end());
        environment = std::make_shared<const probe::Image>(
            render::probeEnvironment(views, layout, a.result.frame, params.probe.decode));
    }
    const render::RenderResult r = renderer->renderNow(render::makePreviewRequest(
        a.result, preview, environment, render::backgroundKey(a.id, layout, a.result.frame)));
    if (!r.ok())
        throw probe::Error(probe::ErrorKind::Internal, "render_failed",
                           "the preview could not be rendered: " + r.error);
    probe::cli::writeFileAtomically(
        o.previewPath, std::string_view(reinterpret_cast<const char*>(r.png.data()), r.png.size()));
}

// The preview's options, parsed as the server parses its query; a refusal names the option as
// typed ("for --size:"), not the query key.
probe::render::PreviewParams parsePreviewOptions(const probe::KeyValues& options) {
    for (const auto& [key, value] : options) {
        try {
            probe::render::parsePreviewParams({{key, value}});
        } catch (const probe::Error& e) {
            std::string message = e.what(), flag = "--" + key;
            std::replace(flag.begin(), flag.end(), '_', '-');
            const std::string named = " for " + key + ":";
            if (const auto at = message.find(named); at != std::string::npos)
                message.replace(at, named.size(), " for " + flag + ":");
            throw Usage{message};
        }
    }
    return probe::render::parsePreviewParams(options);
}

int run(const Options& o) {
    probe::RequestParams params;
    probe::render::PreviewParams preview;
    try {
        params = probe::parseParams(o.params, {}, probe::ParamSpelling::Flag);
        preview = parsePreviewOptions(o.previewParams);
    } catch (const probe::Error& e) {
        throw Usage{e.what()};
    }
    if (!o.previewParams.empty() && o.previewPath.empty())
        throw Usage{"--" + o.previewParams[0].first + " is a --preview option; pass --preview OUT.png"};
    if (o.maxPixels) params.probe.decode.limits.maxPixels = o.maxPixels;
    const bool faces = params.probe.layout == probe::Layout::Faces;
    probe::cli::ExpandedInputs inputs;
    try {
        inputs = probe::cli::expandInputs(o.files, faces);
    } catch (const probe::cli::InputError& e) {
        throw Usage{e.message};
    }
    if (inputs.batch) {
        if (!o.previewPath.empty())
            throw Usage{"--preview renders one probe; got " + std::to_string(inputs.probes.size())};
        return probe::cli::runBatch(inputs.probes, params, o.batch, encodingGiven(o));
    }
    if (!o.batch.outputDir.empty())
        throw Usage{"--output DIR is for many probes (several files or a directory); one "
                    "probe's output goes to stdout"};
    probe::cli::Analysis a =
        probe::cli::analyze(inputs.probes.front(), probe::cli::paramsFor(inputs.probes.front(), params, encodingGiven(o)));
    if (!o.previewPath.empty()) writePreview(o, preview, params, a);
    std::cout << probe::cli::output(a, params, false);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Options o = parseArguments(argc, argv);
        if (o.help) {
            std::cout << kHelp;
            return 0;
        }
        return run(o);
    } catch (const Usage& u) {
        std::cerr << "probe-sh: " << u.message << "\n";
        return kExitUsage;
    } catch (const probe::Error& e) {
        std::cerr << "probe-sh: " << e.what() << "\n";
        return e.kind() == probe::ErrorKind::BadParameter ? kExitUsage : kExitRejected;
    } catch (const std::exception& e) {
        std::cerr << "probe-sh: " << e.what() << "\n";
        return kExitRejected;
    }
}
