// Image decoding from memory through our decode layer, with small limits so that a header
// claiming a huge image is refused before decoding (as the server does).
#include <cstddef>
#include <cstdint>

#include "probe/decode.h"
#include "probe/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    probe::DecodeOptions options;
    options.limits.maxPixels = 1 << 20;
    options.limits.maxDecodedBytes = 16u << 20;
    options.nonfinite = size % 2 ? probe::NonFinitePolicy::Zero : probe::NonFinitePolicy::Reject;
    options.negative = size % 3 ? probe::NegativePolicy::Keep : probe::NegativePolicy::Clamp;
    for (probe::RawFloat raw : {probe::RawFloat::No, probe::RawFloat::LittleEndian}) {
        options.raw = raw;
        try {
            const probe::Decoded d = probe::decodeImage({data, size}, options);
            if (d.image.rgb.size() != d.image.texelCount() * 3) __builtin_trap();
        } catch (const probe::Error&) {
        }
    }
    return 0;
}
