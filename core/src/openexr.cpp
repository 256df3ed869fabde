// OpenEXR scanline files read by blocks of rows with OpenEXR's library (openexr.h).
#include "openexr.h"

#include <OpenEXR/Iex.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfVersion.h>

#include <cstring>
#include <string>
#include <vector>

namespace probe::detail {

namespace {

// The bytes as an OpenEXR input stream that behaves as OpenImageIO's (OpenEXRInputStream over
// its IOMemReader): a read past the end throws, a seek always succeeds, not memory-mapped (so
// that OpenEXR reads every chunk the same way, and never sees a pointer into the caller's
// bytes).
class MemoryStream final : public Imf::IStream {
  public:
    explicit MemoryStream(std::span<const std::uint8_t> bytes)
        : Imf::IStream("probe.exr"), bytes_(bytes) {}
    bool read(char c[], int n) override {
        if (n < 0 || at_ > bytes_.size() || bytes_.size() - at_ < std::size_t(n))
            throw Iex::IoExc("Unexpected end of file.");
        std::memcpy(c, bytes_.data() + at_, std::size_t(n));
        at_ += std::size_t(n);
        return true;
    }
    std::uint64_t tellg() override { return at_; }
    void seekg(std::uint64_t pos) override { at_ = pos; }
    void clear() override {}

  private:
    std::span<const std::uint8_t> bytes_;
    std::uint64_t at_ = 0;
};

// Scanlines per chunk of each compression (the OpenEXR file layout).
std::optional<int> chunkRows(Imf::Compression c) {
    switch (c) {
        case Imf::NO_COMPRESSION:
        case Imf::RLE_COMPRESSION:
        case Imf::ZIPS_COMPRESSION:
            return 1;
        case Imf::ZIP_COMPRESSION:
        case Imf::PXR24_COMPRESSION:
            return 16;
        case Imf::PIZ_COMPRESSION:
        case Imf::B44_COMPRESSION:
        case Imf::B44A_COMPRESSION:
        case Imf::DWAA_COMPRESSION:
            return 32;
        case Imf::DWAB_COMPRESSION:
            return 256;
        default:
            return std::nullopt;
    }
}

constexpr const char* kColour[3] = {"R", "G", "B"};

// What OpenImageIO's read_image gives for channels 0 .. 2: R, G, B as stored, in one float
// format, from one scanline part at the origin.
bool specTaken(const OIIO::ImageSpec& spec) {
    if (spec.nchannels != 3 && spec.nchannels != 4) return false;
    for (int c = 0; c < 3; ++c)
        if (spec.channelnames[std::size_t(c)] != kColour[c]) return false;
    if (spec.nchannels == 4 && spec.channelnames[3] != "A") return false;
    if (!spec.channelformats.empty()) return false;
    if (spec.format != OIIO::TypeDesc::HALF && spec.format != OIIO::TypeDesc::FLOAT) return false;
    return spec.tile_width == 0 && !spec.deep && spec.x == 0 && spec.y == 0 && spec.z == 0 &&
           spec.depth == 1 && spec.width > 0 && spec.height > 0 &&
           spec.get_int_attribute("oiio:subimages", 1) == 1;
}

// The file's own header says the same, with nothing OpenImageIO would treat differently.
bool headerTaken(const Imf::Header& header, int version, const OIIO::ImageSpec& spec) {
    if (Imf::isTiled(version) || Imf::isMultiPart(version) || Imf::isNonImage(version))
        return false;
    if (header.lineOrder() != Imf::INCREASING_Y) return false;
    const Imath::Box2i& dw = header.dataWindow();
    if (dw.min.x != 0 || dw.min.y != 0 || std::int64_t(dw.max.x) + 1 != spec.width ||
        std::int64_t(dw.max.y) + 1 != spec.height)
        return false;
    const Imf::PixelType want = spec.format == OIIO::TypeDesc::HALF ? Imf::HALF : Imf::FLOAT;
    std::vector<std::string> names;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
        const Imf::Channel& ch = c.channel();
        if (ch.type != want || ch.xSampling != 1 || ch.ySampling != 1) return false;
        names.emplace_back(c.name());
    }
    // The channel list is sorted by name: B, G, R or A, B, G, R.
    const std::vector<std::string> rgb{"B", "G", "R"}, rgba{"A", "B", "G", "R"};
    return names == (spec.nchannels == 4 ? rgba : rgb);
}

}  // namespace

std::optional<OpenExrScan> scanOpenExr(std::span<const std::uint8_t> bytes,
                                       const OIIO::ImageSpec& spec) {
    if (!specTaken(spec) || bytes.size() < 8) return std::nullopt;
    try {
        MemoryStream stream(bytes);
        int magic = 0, version = 0;
        stream.read(reinterpret_cast<char*>(&magic), 4);
        stream.read(reinterpret_cast<char*>(&version), 4);
        if (!Imf::isImfMagic(reinterpret_cast<const char*>(bytes.data()))) return std::nullopt;
        Imf::Header header;
        header.readFrom(stream, version);
        if (!headerTaken(header, version, spec)) return std::nullopt;
        const std::optional<int> rows = chunkRows(header.compression());
        if (!rows) return std::nullopt;
        return OpenExrScan{spec.width, spec.height, *rows};
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

// The file opened as OpenImageIO opens it (a multi-part input file and its part 0, with the
// same reconstruction of a damaged chunk offset table), with no line buffers for threads of
// its own: the caller's threads read blocks.
struct OpenExrRows::State {
    explicit State(std::span<const std::uint8_t> bytes)
        : stream(bytes), file(stream, 0), part(file, 0) {
        width = part.header().dataWindow().max.x + 1;
    }
    MemoryStream stream;
    Imf::MultiPartInputFile file;
    Imf::InputPart part;
    int width = 0;
};

OpenExrRows::OpenExrRows(std::span<const std::uint8_t> bytes) {
    try {
        state_ = std::make_unique<State>(bytes);
    } catch (const std::exception& e) {
        throw OpenExrFailure(e.what());
    }
}

OpenExrRows::~OpenExrRows() = default;

void OpenExrRows::read(int y0, int count, float* rgb) {
    const std::size_t xStride = 3 * sizeof(float);
    const std::size_t yStride = xStride * std::size_t(state_->width);
    // OpenEXR addresses row y at base + y * yStride: the base is row 0 of the image, which
    // lies y0 rows before the block (never dereferenced).
    char* base = reinterpret_cast<char*>(rgb) - std::ptrdiff_t(y0) * std::ptrdiff_t(yStride);
    try {
        Imf::FrameBuffer frame;
        for (int c = 0; c < 3; ++c)
            frame.insert(kColour[c],
                         Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xStride, yStride));
        state_->part.setFrameBuffer(frame);
        state_->part.readPixels(y0, y0 + count - 1);
    } catch (const std::exception& e) {
        throw OpenExrFailure(e.what());
    }
}

}  // namespace probe::detail
