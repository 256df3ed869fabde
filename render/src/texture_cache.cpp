#include "texture_cache.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace probe::render::detail {
namespace {

// Largest finite half float: brighter texels would become infinity in RGB16F.
constexpr float kHalfMax = 65504.0f;

std::vector<float> halfRange(const Image& image) {
    std::vector<float> out(image.rgb.size());
    std::transform(image.rgb.begin(), image.rgb.end(), out.begin(), [](float v) {
        return std::isfinite(v) ? std::clamp(v, -kHalfMax, kHalfMax) : 0.0f;
    });
    return out;
}

}  // namespace

TextureCache::~TextureCache() {
    for (const Entry& entry : entries_) glDeleteTextures(1, &entry.texture);
    if (scratch_ != 0) glDeleteTextures(1, &scratch_);
}

GLuint TextureCache::upload(GLuint texture, const Image& image) {
    if (texture == 0) glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);  // 12 bytes per texel: rows are always aligned
    std::vector<float> pixels = halfRange(image);
    // Row 0 of the image (its top, +Y) becomes t = 0, as equirectUv in common.glsl expects.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB16F, image.width, image.height, 0, GL_RGB, GL_FLOAT,
                 pixels.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    ++uploads_;
    return texture;
}

GLuint TextureCache::texture(const std::string& key, const Image& image) {
    if (key.empty()) return scratch_ = upload(scratch_, image);
    auto found = std::find_if(entries_.begin(), entries_.end(),
                              [&](const Entry& entry) { return entry.key == key; });
    if (found != entries_.end()) {
        entries_.splice(entries_.begin(), entries_, found);
        return entries_.front().texture;
    }
    GLuint recycled = 0;
    if (entries_.size() >= capacity_) {
        recycled = entries_.back().texture;
        entries_.pop_back();
    }
    entries_.push_front(Entry{key, upload(recycled, image)});
    return entries_.front().texture;
}

}  // namespace probe::render::detail
