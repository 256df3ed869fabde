#include "png_encode.h"

#include <png.h>

#include <algorithm>
#include <cstring>

namespace probe::render::detail {

namespace {

// libpng reports a failure through this function, which must not return: it keeps the words
// and jumps back to encodePngBottomUp's setjmp.
void onError(png_structp png, png_const_charp message) {
    char* words = static_cast<char*>(png_get_error_ptr(png));
    std::strncpy(words, message ? message : "unknown error", 199);
    words[199] = '\0';
    png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

void appendBytes(png_structp png, png_bytep data, png_size_t size) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + size);
}

void flushNothing(png_structp) {}

}  // namespace

bool encodePngBottomUp(const std::uint8_t* rgba, int width, int height, int compression,
                       std::vector<std::uint8_t>& png, std::string& error) {
    png.clear();
    if (width <= 0 || height <= 0) {
        error = "PNG write: empty image";
        return false;
    }
    // Every object that outlives a longjmp is made before setjmp and not changed after it.
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    const std::size_t rowBytes = std::size_t(width) * 4;
    for (int y = 0; y < height; ++y)  // the image's top row is the last in memory
        rows[std::size_t(y)] = const_cast<png_bytep>(rgba + std::size_t(height - 1 - y) * rowBytes);
    char words[200] = {};
    png_structp writer = png_create_write_struct(PNG_LIBPNG_VER_STRING, words, onError, onWarning);
    png_infop info = writer ? png_create_info_struct(writer) : nullptr;
    if (!writer || !info) {
        png_destroy_write_struct(&writer, nullptr);
        error = "PNG encoder unavailable: out of memory";
        return false;
    }
    if (setjmp(png_jmpbuf(writer))) {
        png_destroy_write_struct(&writer, &info);
        png.clear();
        error = std::string("PNG write: ") + words;
        return false;
    }
    png_set_write_fn(writer, &png, appendBytes, flushNothing);
    png_set_compression_level(writer, std::clamp(compression, 0, 9));
    png_set_IHDR(writer, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGBA,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    // The pixels are sRGB-encoded: sRGB, with the gAMA and cHRM chunks for older readers.
    png_set_sRGB_gAMA_and_cHRM(writer, info, PNG_sRGB_INTENT_ABSOLUTE);
    png_set_rows(writer, info, rows.data());
    png_write_png(writer, info, PNG_TRANSFORM_IDENTITY, nullptr);
    png_destroy_write_struct(&writer, &info);
    return true;
}

}  // namespace probe::render::detail
