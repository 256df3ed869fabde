// libprobe_oiio.so (oiio_plugin.h): OpenImageIO's ImageInput behind the plugin interface.
// The only code of the project's executables that links OpenImageIO.
#include "oiio_plugin.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <memory>

namespace probe::detail {

namespace {

// 8- and 16-bit integer images are sRGB-encoded unless the file says linear.
bool isSrgbEncoded(const OIIO::ImageSpec& spec) {
    if (spec.format.is_floating_point()) return false;
    const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    return cs != "Linear" && cs != "linear";
}

// Colour is radiance, alpha is not a coverage to premultiply by: read colour as stored.
OIIO::ImageSpec readConfig() {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    return config;
}

class Input final : public OiioImage {
  public:
    Input(std::unique_ptr<OIIO::Filesystem::IOMemReader> memory,
          std::unique_ptr<OIIO::ImageInput> input)
        : memory_(std::move(memory)), input_(std::move(input)) {
        const OIIO::ImageSpec& s = input_->spec();
        spec_.width = s.width;
        spec_.height = s.height;
        spec_.depth = s.depth;
        spec_.nchannels = s.nchannels;
        spec_.tileWidth = s.tile_width;
        spec_.tileHeight = s.tile_height;
        spec_.srgb = isSrgbEncoded(s);
        spec_.formatName = input_->format_name();
    }
    const OiioSpec& spec() const override { return spec_; }
    bool readImage(int channels, float* out) override {
        return input_->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out);
    }
    bool readRows(int y0, int y1, int channels, float* out) override {
        if (spec_.tileWidth > 0)
            return input_->read_tiles(0, 0, 0, spec_.width, y0, y1, 0, 1, 0, channels,
                                      OIIO::TypeDesc::FLOAT, out);
        return input_->read_scanlines(0, 0, y0, y1, 0, 0, channels, OIIO::TypeDesc::FLOAT, out);
    }
    std::string error() override { return input_->geterror(); }

  private:
    std::unique_ptr<OIIO::Filesystem::IOMemReader> memory_;  // before input_: outlives it
    std::unique_ptr<OIIO::ImageInput> input_;
    OiioSpec spec_;
};

}  // namespace

}  // namespace probe::detail

extern "C" int probe_oiio_version() { return probe::detail::kOiioPluginVersion; }

extern "C" probe::detail::OiioImage* probe_oiio_open_memory(const std::uint8_t* bytes,
                                                            std::size_t size, const char* format,
                                                            const char* name, std::string* error) {
    auto memory = std::make_unique<OIIO::Filesystem::IOMemReader>(
        const_cast<std::uint8_t*>(bytes), size);
    // Only the plugin of the format told by the magic bytes runs on the bytes.
    auto input = OIIO::ImageInput::create(format, false, nullptr, memory.get());
    OIIO::ImageSpec spec;
    if (input) input->set_ioproxy(memory.get());
    if (!input || !input->open(name, spec, probe::detail::readConfig())) {
        *error = input ? input->geterror() : OIIO::geterror();
        (void)OIIO::geterror();
        return nullptr;
    }
    return new probe::detail::Input(std::move(memory), std::move(input));
}

extern "C" probe::detail::OiioImage* probe_oiio_open_file(const char* path, std::string* error) {
    const OIIO::ImageSpec config = probe::detail::readConfig();
    auto input = OIIO::ImageInput::open(path, &config);
    if (!input) {
        *error = OIIO::geterror();
        return nullptr;
    }
    return new probe::detail::Input(nullptr, std::move(input));
}
