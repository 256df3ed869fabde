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

// One scanline part at the origin in increasing y, channels exactly R, G, B or R, G, B, A of
// one float type, unsubsampled: OpenImageIO's read_image of channels 0 .. 2 gives R, G, B as
// stored (it orders R, G, B, A first, and a single-part file is its only subimage).
std::optional<OpenExrScan> headerTaken(const Imf::Header& header, int version) {
    if (Imf::isTiled(version) || Imf::isMultiPart(version) || Imf::isNonImage(version))
        return std::nullopt;
    if (header.lineOrder() != Imf::INCREASING_Y) return std::nullopt;
    const Imath::Box2i& dw = header.dataWindow();
    if (dw.min.x != 0 || dw.min.y != 0 || dw.max.x < 0 || dw.max.y < 0 ||
        dw.max.x >= (1 << 30) || dw.max.y >= (1 << 30))
        return std::nullopt;
    std::vector<std::string> names;
    std::optional<Imf::PixelType> type;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
        const Imf::Channel& ch = c.channel();
        if (ch.type != Imf::HALF && ch.type != Imf::FLOAT) return std::nullopt;
        if ((type && ch.type != *type) || ch.xSampling != 1 || ch.ySampling != 1)
            return std::nullopt;
        type = ch.type;
        names.emplace_back(c.name());
    }
    // The channel list is sorted by name: B, G, R or A, B, G, R.
    const std::vector<std::string> rgb{"B", "G", "R"}, rgba{"A", "B", "G", "R"};
    if (names != rgb && names != rgba) return std::nullopt;
    OpenExrScan scan;
    scan.width = dw.max.x + 1;
    scan.height = dw.max.y + 1;
    scan.channels = int(names.size());
    return scan;
}

}  // namespace

std::optional<OpenExrScan> scanOpenExr(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < 8) return std::nullopt;
    try {
        MemoryStream stream(bytes);
        int magic = 0, version = 0;
        stream.read(reinterpret_cast<char*>(&magic), 4);
        stream.read(reinterpret_cast<char*>(&version), 4);
        if (!Imf::isImfMagic(reinterpret_cast<const char*>(bytes.data()))) return std::nullopt;
        Imf::Header header;
        header.readFrom(stream, version);
        std::optional<OpenExrScan> scan = headerTaken(header, version);
        const std::optional<int> rows = chunkRows(header.compression());
        if (!scan || !rows) return std::nullopt;
        scan->chunkRows = *rows;
        return scan;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::optional<std::pair<int, int>> openExrSize(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < 8 || !Imf::isImfMagic(reinterpret_cast<const char*>(bytes.data())))
        return std::nullopt;
    try {
        MemoryStream stream(bytes);
        int magic = 0, version = 0;
        stream.read(reinterpret_cast<char*>(&magic), 4);
        stream.read(reinterpret_cast<char*>(&version), 4);
        Imf::Header header;
        header.readFrom(stream, version);
        const Imath::Box2i& dw = header.dataWindow();
        const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1;
        const std::int64_t h = std::int64_t(dw.max.y) - dw.min.y + 1;
        if (w <= 0 || h <= 0 || w > (1 << 30) || h > (1 << 30)) return std::nullopt;
        return std::pair{int(w), int(h)};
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
