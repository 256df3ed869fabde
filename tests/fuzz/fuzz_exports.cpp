// The export writers on arbitrary coefficients (NaN, infinities, huge values included): every
// format renders without crashing, and the JSON ones parse back.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <nlohmann/json.hpp>

#include "probe/error.h"
#include "probe/exports_format.h"
#include "probe/irradiance.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    probe::ProbeResult r;
    r.order = 1 + data[0] % 2;
    r.frame = data[1] % 2 ? probe::Frame::Paper : probe::Frame::ThreeJs;
    r.radiance = probe::RadianceSH(r.order);
    std::size_t at = 2;
    for (auto& c : r.radiance.L)
        for (int ch = 0; ch < 3; ++ch) {
            double v = 0.0;
            if (at + 8 <= size) std::memcpy(&v, data + at, 8);
            at += 8;
            c[ch] = v;
        }
    r.irradiance = probe::irradiance(r.radiance);
    r.matrices = probe::irradianceMatrices(r.radiance);
    for (const char* format : {"json", "threejs", "unity", "gltf", "glsl"}) {
        try {
            const probe::ExportBody body = probe::renderExport(r, std::string(64, 'a'), format);
            if (body.contentType.rfind("application/json", 0) == 0 &&
                !nlohmann::json::accept(body.body))
                __builtin_trap();
        } catch (const probe::Error&) {
        } catch (const nlohmann::json::exception&) {
        }
    }
    return 0;
}
