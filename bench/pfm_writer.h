// Portable float maps (.pfm) for the benchmarks' inputs: "PF", width height, -1 (little-endian),
// then the RGB float rows from the bottom one up.
#pragma once

#include <fstream>
#include <string>

#include "probe/image.h"

namespace probe_bench {

inline void writePfm(const std::string& path, const probe::Image& image) {
    std::ofstream out(path, std::ios::binary);
    out << "PF\n" << image.width << " " << image.height << "\n-1.0\n";
    for (int y = image.height - 1; y >= 0; --y)
        out.write(reinterpret_cast<const char*>(image.row(y)),
                  std::streamsize(sizeof(float) * 3 * image.width));
}

}  // namespace probe_bench
