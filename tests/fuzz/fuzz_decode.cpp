// Image decoding from memory through our decode layer, with small limits so that a header
// claiming a huge image is refused before decoding (as the server does). Our Radiance, OpenEXR
// and PFM readers are checked against OpenImageIO on every input of their format: the same
// floats bit for bit, or the same refusal (kind, code and words); they must never accept what
// OpenImageIO refuses.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "probe/decode.h"
#include "probe/error.h"

namespace {

struct Outcome {
    std::optional<probe::Decoded> decoded;
    probe::ErrorKind kind = probe::ErrorKind::Internal;
    std::string code, message;
};

Outcome decode(const std::uint8_t* data, std::size_t size, const probe::DecodeOptions& options) {
    Outcome o;
    try {
        o.decoded = probe::decodeImage({data, size}, options);
        if (o.decoded->image.rgb.size() != o.decoded->image.texelCount() * 3) __builtin_trap();
    } catch (const probe::Error& e) {
        o.kind = e.kind();
        o.code = e.code();
        o.message = e.what();
    }
    return o;
}

bool same(const Outcome& a, const Outcome& b) {
    if (a.decoded.has_value() != b.decoded.has_value()) return false;
    if (!a.decoded) return a.kind == b.kind && a.code == b.code && a.message == b.message;
    const probe::Image &x = a.decoded->image, &y = b.decoded->image;
    return x.width == y.width && x.height == y.height && x.rgb.size() == y.rgb.size() &&
           std::memcmp(x.rgb.data(), y.rgb.data(), x.rgb.size() * sizeof(float)) == 0 &&
           a.decoded->counts.negative == b.decoded->counts.negative &&
           a.decoded->counts.nonfinite == b.decoded->counts.nonfinite;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    probe::DecodeOptions options;
    options.limits.maxPixels = 1 << 20;
    options.limits.maxDecodedBytes = 16u << 20;
    options.nonfinite = size % 2 ? probe::NonFinitePolicy::Zero : probe::NonFinitePolicy::Reject;
    options.negative = size % 3 ? probe::NegativePolicy::Keep : probe::NegativePolicy::Clamp;
    options.threads = 1 + int(size % 3);
    for (probe::RawFloat raw : {probe::RawFloat::No, probe::RawFloat::LittleEndian}) {
        options.raw = raw;
        const Outcome fast = decode(data, size, options);
        const bool radiance = size >= 2 && data[0] == '#' && data[1] == '?';
        const bool openexr =
            size >= 4 && data[0] == 0x76 && data[1] == 0x2f && data[2] == 0x31 && data[3] == 0x01;
        const bool pfm = size >= 2 && data[0] == 'P' && (data[1] == 'F' || data[1] == 'f');
        if (raw == probe::RawFloat::No && (radiance || openexr || pfm)) {
            probe::DecodeOptions oracle = options;
            oracle.radiance = probe::RadianceReader::OpenImageIO;
            oracle.openexr = probe::OpenExrReader::OpenImageIO;
            oracle.pfm = probe::PfmReader::OpenImageIO;
            if (!same(fast, decode(data, size, oracle))) __builtin_trap();
        }
    }
    return 0;
}
