// Every reader as a row-block source (image_sources.h).
#include "image_sources.h"

#include <algorithm>
#include <bit>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <functional>
#include <mutex>
#include <numeric>
#include <vector>

#include "image_input.h"
#include "openexr_blocks.h"
#include "pfm.h"
#include "probe/error.h"
#include "radiance_decode.h"

namespace probe::detail {

namespace {

// Debevec's raw .float: square, RGB float32, rows top-down, no header; any rows at once.
RowBlockSource rawFloatSource(std::span<const std::uint8_t> bytes, RawFloat order,
                              const DecodeLimits& limits) {
    const int side = rawFloatSide(bytes.size());
    checkLimits(std::uint64_t(side), std::uint64_t(side), limits);
    RowBlockSource s;
    s.width = s.height = side;
    s.header = {side, side, 3, "float"};
    const bool swap = (order == RawFloat::BigEndian) != (std::endian::native == std::endian::big);
    s.rows = [bytes, side, swap](int, int y0, int count, float* rgb, RowScratch&) {
        const std::size_t floats = std::size_t(side) * 3 * std::size_t(count);
        const std::uint8_t* src = bytes.data() + std::size_t(y0) * std::size_t(side) * 12;
        std::memcpy(rgb, src, floats * 4);
        if (!swap) return;
        for (std::size_t i = 0; i < floats; ++i) {
            std::uint32_t u;
            std::memcpy(&u, rgb + i, 4);
            u = __builtin_bswap32(u);
            std::memcpy(rgb + i, &u, 4);
        }
    };
    return s;
}

// Our reader of the bytes' format, when `options` choose it and it takes the file.
std::optional<RowBlockSource> ourSource(std::span<const std::uint8_t> bytes,
                                        const FormatInfo& format, const DecodeOptions& options) {
    switch (format.format) {
        case ImageFormat::Radiance:
            if (options.radiance == RadianceReader::Fast)
                return radianceSource(bytes, options.limits);
            break;
        case ImageFormat::OpenExr:
            if (options.openexr == OpenExrReader::Fast) return openExrSource(bytes, options.limits);
            break;
        case ImageFormat::Pfm:
            if (options.pfm == PfmReader::Fast)
                if (const std::optional<PfmHeader> h = takePfm(bytes, options.limits))
                    return pfmRowBlocks(bytes, *h);
            break;
        default:
            break;
    }
    return std::nullopt;
}

// An OpenImageIO image read band after band in row order: a worker waits for its band's turn
// (blocks are handed out in increasing order, so the earliest one never waits). Rows asked for
// again after the first pass are read under the lock, in any order: a read above the last one
// opens the image anew (PNG and JPEG readers only go forward).
struct OiioReader {
    std::unique_ptr<OiioImage> input;
    std::function<std::unique_ptr<OiioImage>()> reopen;
    int position = 0;  // the row after the last one read
    int colour = 3;    // RGB, or grey (with or without alpha) copied to the three channels
    std::mutex mutex;
    std::condition_variable turn;
    int nextRow = 0;
    std::exception_ptr failure;  // the first read's error: every waiting worker throws it too
    std::vector<float> grey;

    void read(int y0, int count, float* rgb) {
        std::unique_lock lock(mutex);
        turn.wait(lock, [&] { return failure || y0 <= nextRow; });
        if (failure) std::rethrow_exception(failure);
        try {
            readLocked(y0, count, rgb);
        } catch (...) {
            failure = std::current_exception();
            turn.notify_all();
            throw;
        }
        nextRow = std::max(nextRow, y0 + count);
        turn.notify_all();
    }

    void readLocked(int y0, int count, float* rgb) {
        if (y0 < position && reopen) input = reopen();
        position = y0 + count;
        const std::size_t texels = std::size_t(input->spec().width) * std::size_t(count);
        if (colour == 1) grey.resize(texels);
        float* target = colour == 3 ? rgb : grey.data();
        if (!input->readRows(y0, y0 + count, colour, target)) {
            const std::string why = input->error();
            throw Error(ErrorKind::Unusable, "corrupt_image",
                        "the image could not be decoded (truncated or corrupt): " +
                            why.substr(0, std::min<std::size_t>(why.size(), 200)));
        }
        if (colour == 1)
            for (std::size_t i = 0; i < texels; ++i)
                rgb[i * 3] = rgb[i * 3 + 1] = rgb[i * 3 + 2] = grey[i];
    }
};

// Six faces side by side: per worker, a face's rows are read into a buffer of their own and
// copied into the strip's rows.
struct Faces {
    std::array<RowBlockSource, 6> faces;
    std::vector<std::vector<float>> buffers;  // per worker
};

const char* const kFaceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};

}  // namespace

RowBlockSource oiioSource(std::unique_ptr<OiioImage> input,
                          std::function<std::unique_ptr<OiioImage>()> reopen,
                          const DecodeLimits& limits, int bandRows) {
    const OiioSpec spec = input->spec();
    checkLimits(std::uint64_t(std::max(spec.width, 0)), std::uint64_t(std::max(spec.height, 0)),
                limits);
    if (spec.nchannels < 1)
        throw Error(ErrorKind::Unusable, "no_channels", "the image has no channels");
    auto reader = std::make_shared<OiioReader>();
    reader->input = std::move(input);
    reader->reopen = std::move(reopen);
    reader->colour = spec.nchannels >= 3 ? 3 : 1;
    RowBlockSource s;
    s.width = spec.width;
    s.height = spec.height;
    s.chunkRows = spec.tileHeight > 0 ? spec.tileHeight : std::max(1, bandRows);
    s.srgb = spec.srgb;
    s.rereadReopens = true;  // OiioReader::read goes back by opening the file again
    s.header = {spec.width, spec.height, spec.nchannels, spec.formatName};
    OiioReader* r = reader.get();
    s.rows = [r](int, int y0, int count, float* rgb, RowScratch&) { r->read(y0, count, rgb); };
    s.keep = std::move(reader);
    return s;
}

// OpenImageIO's reader for the bytes, whatever their format (after our header checks).
RowBlockSource openOiioSource(std::span<const std::uint8_t> bytes, const DecodeLimits& limits) {
    OpenedImage opened = openImage(bytes, limits);
    return oiioSource(
        std::move(opened.input), [bytes, limits] { return openImage(bytes, limits).input; },
        limits);
}

RowBlockSource openSource(std::span<const std::uint8_t> bytes, const DecodeOptions& options) {
    if (options.raw != RawFloat::No) return rawFloatSource(bytes, options.raw, options.limits);
    if (bytes.empty()) throw Error(ErrorKind::Undecodable, "empty_body", "the probe file is empty");
    const std::optional<FormatInfo> format = sniffFormat(bytes);
    if (!format) notAnImage("");
    if (format->format == ImageFormat::OpenExr) walkExrHeader(bytes, options.limits);
    if (std::optional<RowBlockSource> ours = ourSource(bytes, *format, options))
        return std::move(*ours);
    return openOiioSource(bytes, options.limits);
}

RowBlockSource imageSource(const Image& image) {
    RowBlockSource s;
    s.width = image.width;
    s.height = image.height;
    s.header = {image.width, image.height, 3, "image"};
    s.finiteNonNegative = true;  // taken as they are: no rules run
    const Image* im = &image;
    s.rows = [im](int, int y0, int count, float* rgb, RowScratch&) {
        std::memcpy(rgb, im->row(y0),
                    sizeof(float) * 3 * std::size_t(im->width) * std::size_t(count));
    };
    return s;
}

RowBlockSource facesSource(std::array<RowBlockSource, 6> faces) {
    const int F = faces[0].width;
    for (int f = 0; f < 6; ++f) {
        const RowBlockSource& face = faces[std::size_t(f)];
        if (face.width != face.height || face.width != F || F <= 0)
            throw Error(ErrorKind::Unusable, "wrong_shape",
                        std::string("cube faces must be square and of one size: face ") +
                            kFaceNames[f] + " is " + std::to_string(face.width) + "x" +
                            std::to_string(face.height) + ", face px is " + std::to_string(F) +
                            "x" + std::to_string(faces[0].height));
    }
    RowBlockSource s;
    s.width = 6 * F;
    s.height = F;
    s.header = {6 * F, F, 3, "faces"};
    for (const RowBlockSource& face : faces) s.chunkRows = std::lcm(s.chunkRows, face.chunkRows);
    s.chunkRows = std::min(s.chunkRows, F);
    s.rereadReopens = std::any_of(faces.begin(), faces.end(),
                                  [](const RowBlockSource& f) { return f.rereadReopens; });
    auto state = std::make_shared<Faces>(Faces{std::move(faces), {}});
    Faces* st = state.get();
    s.start = [st](int workers) {
        st->buffers.resize(std::size_t(workers));
        for (RowBlockSource& face : st->faces)
            if (face.start) face.start(workers);
    };
    s.rows = [st, F](int worker, int y0, int count, float* rgb, RowScratch& scratch) {
        std::vector<float>& buffer = st->buffers[std::size_t(worker)];
        const std::size_t row = std::size_t(F) * 3;
        buffer.resize(row * std::size_t(count));
        for (std::size_t f = 0; f < 6; ++f) {
            st->faces[f].rows(worker, y0, count, buffer.data(), scratch);
            for (int j = 0; j < count; ++j)
                std::memcpy(rgb + (std::size_t(j) * 6 + f) * row,
                            buffer.data() + std::size_t(j) * row, sizeof(float) * row);
        }
    };
    // Each face's rules on its part of every row (its own sRGB flag, its own fast path).
    s.rules = [st, F](float* rgb, int y0, int count, const DecodeOptions& options,
                      PixelCounts& counts) {
        const std::size_t row = std::size_t(F) * 3;
        for (std::size_t f = 0; f < 6; ++f)
            for (int j = 0; j < count; ++j)
                applySourceRules(st->faces[f], rgb + (std::size_t(j) * 6 + f) * row, y0 + j, 1,
                                 options, counts);
    };
    s.keep = std::move(state);
    return s;
}

}  // namespace probe::detail
