#include "png_encode.h"

#include <algorithm>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace probe::render::detail {

bool encodePngBottomUp(const std::uint8_t* rgba, int width, int height, int compression,
                       std::vector<std::uint8_t>& png, std::string& error) {
    png.clear();
    OIIO::Filesystem::IOVecOutput memory(png);
    auto out = OIIO::ImageOutput::create("png", &memory);
    if (!out) {
        error = "PNG encoder unavailable: " + OIIO::geterror();
        return false;
    }
    OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("png:compressionLevel", std::clamp(compression, 0, 9));
    if (!out->set_ioproxy(&memory) || !out->open("preview.png", spec)) {
        error = "PNG open: " + out->geterror();
        return false;
    }
    // Start at the last row in memory (the image's top) and walk backwards.
    const auto rowBytes = OIIO::stride_t(width) * 4;
    const std::uint8_t* top = rgba + OIIO::stride_t(height - 1) * rowBytes;
    bool ok = out->write_image(OIIO::TypeDesc::UINT8, top, 4, -rowBytes);
    ok = out->close() && ok;
    if (!ok) {
        error = "PNG write: " + out->geterror();
        return false;
    }
    return true;
}

}  // namespace probe::render::detail
