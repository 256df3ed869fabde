// Internal to core: the interface of libprobe_oiio.so, the project's small library around
// OpenImageIO. The executables do not link OpenImageIO (its Debian build pulls in ~260 shared
// libraries, ~0.3 s and ~130 MB before main); core opens this library with dlopen the first
// time an image needs OpenImageIO (oiio_library.h), so the formats our own readers take
// (Radiance, OpenEXR, PFM, raw .float) never load it. Both sides are built by this project
// with one compiler and standard library, so the interface is a C++ abstract class reached
// through two extern "C" entry points, checked by a version number.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace probe::detail {

// What core needs of OpenImageIO's ImageSpec of subimage 0.
struct OiioSpec {
    int width = 0, height = 0, depth = 1;
    int nchannels = 0;
    int tileWidth = 0, tileHeight = 0;  // 0: scanlines
    bool srgb = false;                  // 8- or 16-bit integer pixels not marked linear
    std::string formatName;             // OpenImageIO's ("png", "tiff", "openexr", ...)
};

// One opened image (OpenImageIO's ImageInput). Reads give channels 0 .. channels - 1 as
// float, interleaved, rows top-down, colour as stored (alpha never premultiplied).
class OiioImage {
  public:
    virtual ~OiioImage() = default;
    virtual const OiioSpec& spec() const = 0;
    // The whole image. False on failure, error() then says why.
    virtual bool readImage(int channels, float* out) = 0;
    // Rows y0 .. y1 - 1 (a tiled image: a whole row of tiles, y0 a multiple of tileHeight).
    virtual bool readRows(int y0, int y1, int channels, float* out) = 0;
    // OpenImageIO's words for the last failure (empty when it gave none).
    virtual std::string error() = 0;
};

// Bumped whenever anything above changes: a library of another version is refused.
inline constexpr int kOiioPluginVersion = 1;

}  // namespace probe::detail

// The entry points (resolved with dlsym by these names).
extern "C" {
// kOiioPluginVersion of the library.
int probe_oiio_version();
// `bytes` (which must outlive the result) opened with OpenImageIO's plugin `format` ("png",
// ...) as if named `name`. nullptr on failure, with OpenImageIO's words in *error.
probe::detail::OiioImage* probe_oiio_open_memory(const std::uint8_t* bytes, std::size_t size,
                                                 const char* format, const char* name,
                                                 std::string* error);
// The file at `path`, its format told by OpenImageIO. nullptr on failure, words in *error.
probe::detail::OiioImage* probe_oiio_open_file(const char* path, std::string* error);
}
