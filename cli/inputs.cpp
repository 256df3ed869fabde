#include "inputs.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <optional>
#include <system_error>

namespace probe::cli {
namespace fs = std::filesystem;
namespace {

constexpr std::array<const char*, 6> kFaces = {"px", "nx", "py", "ny", "pz", "nz"};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

// The face a file name stands for: its stem is px, nx, ..., or ends in _px, -px, .px.
std::optional<std::size_t> faceOf(const fs::path& file) {
    const std::string stem = lower(file.stem().string());
    for (std::size_t i = 0; i < kFaces.size(); ++i) {
        const std::string face = kFaces[i];
        if (stem == face) return i;
        if (stem.size() > face.size() && stem.compare(stem.size() - face.size(), face.size(), face) == 0) {
            const char before = stem[stem.size() - face.size() - 1];
            if (before == '_' || before == '-' || before == '.') return i;
        }
    }
    return std::nullopt;
}

// A directory's images, sorted by name.
std::vector<fs::path> imagesIn(const fs::path& dir) {
    std::vector<fs::path> images;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        std::error_code e2;
        if (entry.is_regular_file(e2) && isImageName(entry.path().filename().string()))
            images.push_back(entry.path());
    }
    if (ec) throw InputError{"cannot list " + dir.string() + ": " + ec.message()};
    std::sort(images.begin(), images.end());
    return images;
}

// The six faces of a directory that holds exactly one image per face, in order px..nz.
std::optional<std::vector<std::string>> sixFaces(const std::vector<fs::path>& images) {
    if (images.size() != 6) return std::nullopt;
    std::vector<std::string> faces(6);
    for (const fs::path& image : images) {
        const std::optional<std::size_t> face = faceOf(image);
        if (!face || !faces[*face].empty()) return std::nullopt;
        faces[*face] = image.string();
    }
    return faces;
}

}  // namespace

bool isImageName(const std::string& name) {
    static const char* kExtensions[] = {".hdr", ".pic", ".exr", ".pfm", ".float", ".tif",
                                        ".tiff", ".png", ".jpg", ".jpeg"};
    const std::string ext = lower(fs::path(name).extension().string());
    return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

ExpandedInputs expandInputs(const std::vector<std::string>& args, bool faces) {
    ExpandedInputs out;
    std::vector<std::string> loose;  // files named directly, in order
    for (const std::string& arg : args) {
        std::error_code ec;
        if (arg == "-") {
            out.probes.push_back({"-", {}, true});
            continue;
        }
        if (!fs::is_directory(arg, ec)) {
            if (faces) {
                loose.push_back(arg);
            } else {
                out.probes.push_back({arg, {arg}, false});
            }
            continue;
        }
        out.batch = true;
        const std::vector<fs::path> images = imagesIn(arg);
        if (images.empty()) throw InputError{"no images in the directory " + arg};
        if (auto six = sixFaces(images)) {
            out.probes.push_back({arg, *six, false});
        } else if (faces) {
            throw InputError{"--layout faces: the directory " + arg +
                             " does not hold six faces named px nx py ny pz nz"};
        } else {
            for (const fs::path& image : images)
                out.probes.push_back({image.string(), {image.string()}, false});
        }
    }
    if (faces && !loose.empty()) {
        if (loose.size() != 6)
            throw InputError{"--layout faces needs six files px nx py ny pz nz, got " +
                             std::to_string(loose.size())};
        out.probes.push_back({loose[0], loose, false});
    }
    if (out.probes.empty()) throw InputError{"no probe file given (see --help)"};
    if (out.probes.size() > 1) out.batch = true;
    return out;
}

}  // namespace probe::cli
