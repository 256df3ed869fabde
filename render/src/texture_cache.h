// Background textures of one GL context, keyed by a caller's string, least recently used
// evicted: a probe's environment is uploaded once, not per preview.
#pragma once

#include <cstddef>
#include <list>
#include <string>

#include <GLES3/gl3.h>

#include "probe/image.h"

namespace probe::render::detail {

class TextureCache {
public:
    explicit TextureCache(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
    ~TextureCache();  // deletes the textures: the context must be current
    TextureCache(const TextureCache&) = delete;
    TextureCache& operator=(const TextureCache&) = delete;

    // The texture holding `image` (an RGB16F equirect, linear filtering, wrapping around in u).
    // An empty key uploads into a scratch texture that the next empty key reuses.
    GLuint texture(const std::string& key, const Image& image);
    std::size_t uploads() const { return uploads_; }

private:
    struct Entry {
        std::string key;
        GLuint texture;
    };
    GLuint upload(GLuint texture, const Image& image);

    std::size_t capacity_;
    std::list<Entry> entries_;  // most recently used first
    GLuint scratch_ = 0;
    std::size_t uploads_ = 0;
};

}  // namespace probe::render::detail
