// probe-sh: prints the probe document of one probe file (or six cube faces) as JSON.
// Exit codes: 0 success, 2 usage error, 3 input unreadable or rejected; reasons on stderr.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "probe/document.h"
#include "probe/error.h"
#include "probe/exports_format.h"
#include "probe/params.h"
#include "probe/probe_id.h"
#include "probe/render/probe_preview.h"
#include "probe/render/renderer.h"
#include "probe/stream.h"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitRejected = 3;

constexpr const char* kHelp = R"(usage: probe-sh [options] FILE
       probe-sh --layout faces [options] PX NX PY NY PZ NZ

Projects a light probe onto the Ramamoorthi-Hanrahan SH basis and prints the probe
document (coefficients, irradiance, the matrices M with E(n) = n^T M n, stats, timings).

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
  --tolerance EPS  project the coarsest box-filtered level whose estimated relative
                   coefficient error is <= EPS (default 0: full resolution)
  --rotate DEG     turn the environment about +Y of the frame by DEG in [-360, 360]
                   (three.js makeRotationY; exact on the coefficients; default 0)
  --sun 0|1        1: the dominant light as a directional light (document `sun`, exports)
                   beside the residual SH of the rest (document `residual`; default 0)
  --format F       json|threejs|unity|gltf|glsl|filament (default json: the document; the others
                   print that export instead, see docs/exports.md)
  --max-pixels N   refuse images with more pixels (default 134217728)
  --preview OUT.png  also render the preview image of GET /v1/probes/{id}/preview.png
                   (headless EGL), with its options:
    --size N (256, up to 2048)  --exposure EV|auto (0)  --tonemap none|aces (none)
    --background 0|1 (0)  --light x,y,z|off  --intensity I|r,g,b  --specular S|r,g,b
    --hardness H  --ambient A|r,g,b  --env-strength S   (the point light is off by default)
  --help           this text

exit status: 0 success, 2 usage error, 3 input unreadable or rejected.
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
};

Options parseArguments(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            o.help = true;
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
            try {
                o.maxPixels = std::stoull(value);
            } catch (...) {
                throw Usage{"--max-pixels needs a positive integer, not " + value};
            }
        } else {
            throw Usage{"unknown option --" + name + " (see --help)"};
        }
    }
    return o;
}

[[noreturn]] void unreadable(const std::string& path, int err) {
    throw probe::Error(probe::ErrorKind::Undecodable, "unreadable",
                       "cannot read " + path + ": " + std::generic_category().message(err));
}

// The whole file, or one line with the system's reason (a missing file, no permission, a
// directory) instead of a C++ library's words.
std::string readFile(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) unreadable(path, EISDIR);
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) unreadable(path, errno ? errno : EIO);
    std::string bytes;
    try {
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } catch (const std::ios_base::failure&) {
        unreadable(path, errno ? errno : EIO);
    }
    if (in.bad()) unreadable(path, errno ? errno : EIO);
    return bytes;
}

std::span<const std::uint8_t> asBytes(const std::string& s) {
    return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct Analysis {
    probe::ProbeResult result;
    std::string id;
    std::vector<std::string> parts;  // the file bytes, when read (not for a streamed file)
};

Analysis analyze(const Options& o, const probe::RequestParams& params, bool faces) {
    Analysis a;
    // Large single images: project while decoding by scanlines, memory bounded (stream.h).
    // sun=1 reads the sun's texels and the sky around them: the image stays in memory.
    if (!faces && !params.probe.sun && probe::streamingPays(o.files[0], params.probe)) {
        probe::StreamOptions so;
        so.probe = params.probe;
        a.result = probe::analyzeProbeFile(o.files[0], so);
        a.id = probe::probeIdOfFile(o.files[0]);
        return a;
    }
    for (const auto& f : o.files) a.parts.push_back(readFile(f));
    if (faces) {
        const auto& b = a.parts;
        a.result = probe::analyzeFaces({asBytes(b[0]), asBytes(b[1]), asBytes(b[2]), asBytes(b[3]),
                                        asBytes(b[4]), asBytes(b[5])},
                                       params.probe);
    } else {
        a.result = probe::analyzeProbe(asBytes(a.parts[0]), params.probe);
    }
    const std::vector<std::string_view> views(a.parts.begin(), a.parts.end());
    a.id = probe::probeId(views);
    return a;
}

// Writes to a temporary file beside `path`, then renames: never a half-written image.
void writeFileAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    const std::string temp = path + ".tmp";
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        if (!out) {
            std::remove(temp.c_str());
            throw probe::Error(probe::ErrorKind::Internal, "write_failed", "cannot write " + path);
        }
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        std::remove(temp.c_str());
        throw probe::Error(probe::ErrorKind::Internal, "write_failed", "cannot write " + path);
    }
}

// The same image as GET /v1/probes/{id}/preview.png with the same parameters.
void writePreview(const Options& o, const probe::render::PreviewParams& preview,
                  const probe::RequestParams& params, Analysis& a) {
    namespace render = probe::render;
    const auto renderer = render::Renderer::create(1);
    if (!renderer->available())
        throw probe::Error(probe::ErrorKind::Internal, "renderer_unavailable",
                           "no EGL renderer for --preview: " + renderer->unavailableReason());
    std::shared_ptr<const probe::Image> environment;
    const probe::Layout layout = a.result.layout.layout;
    if (preview.background) {
        if (a.parts.empty()) a.parts.push_back(readFile(o.files[0]));
        const std::vector<std::string_view> views(a.parts.begin(), a.parts.end());
        environment = std::make_shared<const probe::Image>(
            render::probeEnvironment(views, layout, a.result.frame, params.probe.decode));
    }
    const render::RenderResult r = renderer->renderNow(render::makePreviewRequest(
        a.result, preview, environment, render::backgroundKey(a.id, layout, a.result.frame)));
    if (!r.ok())
        throw probe::Error(probe::ErrorKind::Internal, "render_failed",
                           "the preview could not be rendered: " + r.error);
    writeFileAtomically(o.previewPath, r.png);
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
    probe::RequestParams base;
    if (o.files.size() == 1 && endsWith(o.files[0], ".float"))
        base.probe.decode.raw = probe::RawFloat::BigEndian;
    probe::RequestParams params;
    probe::render::PreviewParams preview;
    try {
        params = probe::parseParams(o.params, base, probe::ParamSpelling::Flag);
        preview = parsePreviewOptions(o.previewParams);
    } catch (const probe::Error& e) {
        throw Usage{e.what()};
    }
    if (!o.previewParams.empty() && o.previewPath.empty())
        throw Usage{"--" + o.previewParams[0].first + " is a --preview option; pass --preview OUT.png"};
    if (o.maxPixels) params.probe.decode.limits.maxPixels = o.maxPixels;
    const bool faces = params.probe.layout == probe::Layout::Faces;
    if (faces && o.files.size() != 6)
        throw Usage{"--layout faces needs six files px nx py ny pz nz, got " +
                    std::to_string(o.files.size())};
    if (!faces && o.files.size() != 1)
        throw Usage{"expected one probe file, got " + std::to_string(o.files.size()) +
                    " (six cube faces need --layout faces)"};

    Analysis a = analyze(o, params, faces);
    if (!o.previewPath.empty()) writePreview(o, preview, params, a);
    if (params.format == "json")
        std::cout << probe::probeDocument(a.result, a.id).dump(2) << "\n";
    else
        std::cout << probe::renderExport(a.result, a.id, params.format).body;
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
