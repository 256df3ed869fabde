// A decoded probe image: linear RGB radiance as float, rows top-down.
#pragma once

#include <cstddef>
#include <vector>

namespace probe {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;  // 3 floats per texel, row-major, top row first

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * std::size_t(h) * 3, 0.0f) {}

    std::size_t texelCount() const { return std::size_t(width) * std::size_t(height); }
    float* texel(int x, int y) { return &rgb[(std::size_t(y) * std::size_t(width) + x) * 3]; }
    const float* texel(int x, int y) const {
        return &rgb[(std::size_t(y) * std::size_t(width) + x) * 3];
    }
    const float* row(int y) const { return &rgb[std::size_t(y) * std::size_t(width) * 3]; }
};

}  // namespace probe
