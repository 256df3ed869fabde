// Windowing the SH coefficients against ringing (Sloan, "Stupid Spherical Harmonics Tricks",
// and "Deringing Spherical Harmonics"): each band l is scaled by w_l.
//   hann     w_l = (1 + cos(pi l/(N+1)))/2, N the order
//   lanczos  w_l = sinc(l/(N+1)) = sin(pi l/(N+1)) / (pi l/(N+1))
//   dering   the mildest member of w_l(t) = 1/(1 + t l^2 (l+1)^2) for which the irradiance
//            E(n) >= 0 on the whole sphere (for every channel); t = 0 (no change) when E is
//            non-negative already. E is searched at 1024 Fibonacci normals, then refined locally.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "probe/coefficients.h"

namespace probe {

enum class Window { None, Hann, Lanczos, Dering };

std::string_view windowName(Window window);  // "none", "hann", "lanczos", "dering"
std::optional<Window> parseWindow(std::string_view name);

struct WindowResult {
    RadianceSH radiance;                      // windowed
    std::array<double, kMaxOrder + 1> factors{};  // w_l, l = 0..order
    double strength = 0.0;                    // t of the dering family (0 for the others)
    double minIrradianceBefore = 0.0;         // min over the sphere and channels of E(n)
    double minIrradianceAfter = 0.0;
};

WindowResult applyWindow(const RadianceSH& radiance, Window window);

// min over unit n and the three channels of E(n) = sum A_l L_lm Y_lm(n).
double minimumIrradiance(const RadianceSH& radiance);

}  // namespace probe
