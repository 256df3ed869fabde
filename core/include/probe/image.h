// A decoded probe image: linear RGB radiance as float, rows top-down.
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace probe {

// std::allocator whose value-initialisation is default-initialisation: a vector of floats
// sized with it is left unwritten, for a decoder that overwrites every element (no zero-fill
// pass over memory that is about to be written).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

struct Image {
    int width = 0;
    int height = 0;
    // 3 floats per texel, row-major, top row first.
    std::vector<float, DefaultInitAllocator<float>> rgb;

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * std::size_t(h) * 3, 0.0f) {}
    // Unwritten texels: for a decoder that writes every one of them.
    static Image uninitialised(int w, int h) {
        Image image;
        image.width = w;
        image.height = h;
        image.rgb.resize(std::size_t(w) * std::size_t(h) * 3);
        return image;
    }

    std::size_t texelCount() const { return std::size_t(width) * std::size_t(height); }
    float* texel(int x, int y) { return &rgb[(std::size_t(y) * std::size_t(width) + x) * 3]; }
    const float* texel(int x, int y) const {
        return &rgb[(std::size_t(y) * std::size_t(width) + x) * 3];
    }
    const float* row(int y) const { return &rgb[std::size_t(y) * std::size_t(width) * 3]; }
};

}  // namespace probe
