// Windows against ringing; the dering search (window.h).
#include "probe/window.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "probe/irradiance.h"
#include "quadrature.h"

namespace probe {

using std::numbers::pi;

std::string_view windowName(Window window) {
    switch (window) {
        case Window::None:
            return "none";
        case Window::Hann:
            return "hann";
        case Window::Lanczos:
            return "lanczos";
        case Window::Dering:
            return "dering";
    }
    return "none";
}

std::optional<Window> parseWindow(std::string_view name) {
    for (Window w : {Window::None, Window::Hann, Window::Lanczos, Window::Dering})
        if (windowName(w) == name) return w;
    return std::nullopt;
}

namespace {

RadianceSH scaled(const RadianceSH& L, const std::array<double, kMaxOrder + 1>& w) {
    RadianceSH out = L;
    for (int l = 0; l <= L.order; ++l)
        for (int m = -l; m <= l; ++m) out.L[shIndex(l, m)] *= w[l];
    return out;
}

// The search's starting grid: 1024 Fibonacci normals and the basis at each up to order 2,
// Y[k * count + i] (shEvaluate's values at order 2, whose first bands are those of every lower
// order; higher orders evaluate the basis at each normal).
constexpr int kGridOrder = 2;

struct NormalGrid {
    std::vector<glm::dvec3> normals;
    std::vector<double> Y;
};

const NormalGrid& normalGrid() {
    static const NormalGrid grid = [] {
        NormalGrid g;
        g.normals = detail::fibonacciSphere(1024);
        const std::size_t n = g.normals.size();
        const std::size_t count = std::size_t(coefficientCount(kGridOrder));
        g.Y.resize(count * n);
        double Y[kMaxCoefficients];
        for (std::size_t i = 0; i < n; ++i) {
            shEvaluate(kGridOrder, g.normals[i], Y);
            for (std::size_t k = 0; k < count; ++k) g.Y[k * n + i] = Y[k];
        }
        return g;
    }();
    return grid;
}

double minChannel(const RadianceSH& L, glm::dvec3 n) {
    const glm::dvec3 e = evaluateIrradiance(L, n);
    return std::min({e.x, e.y, e.z});
}

// minChannel at every normal of the grid, with its index: evaluateIrradiance's sums, term by
// term in its order ((A_l L_lm) Y_lm), over all the normals at once.
std::vector<std::pair<double, int>> gridMinima(const RadianceSH& L) {
    const NormalGrid& g = normalGrid();
    const std::size_t n = g.normals.size();
    std::vector<std::pair<double, int>> values;
    values.reserve(n);
    if (L.order > kGridOrder) {
        for (std::size_t i = 0; i < n; ++i) values.push_back({minChannel(L, g.normals[i]), int(i)});
        return values;
    }
    std::vector<double> r(n, 0.0), gr(n, 0.0), b(n, 0.0);
    for (int l = 0; l <= L.order; ++l)
        for (int m = -l; m <= l; ++m) {
            const std::size_t k = std::size_t(shIndex(l, m));
            const glm::dvec3 c = cosineLobe(l) * L.L[k];
            const double* Y = g.Y.data() + k * n;
            for (std::size_t i = 0; i < n; ++i) {
                r[i] += c.x * Y[i];
                gr[i] += c.y * Y[i];
                b[i] += c.z * Y[i];
            }
        }
    for (std::size_t i = 0; i < n; ++i) values.push_back({std::min({r[i], gr[i], b[i]}), int(i)});
    return values;
}

}  // namespace

double minimumIrradiance(const RadianceSH& L) {
    const auto& normals = normalGrid().normals;
    std::vector<std::pair<double, int>> values = gridMinima(L);
    const int keep = std::min<int>(6, int(values.size()));
    std::partial_sort(values.begin(), values.begin() + keep, values.end());
    double best = values[0].first;
    // Pattern search on the sphere around the lowest samples (spacing ~0.11 rad).
    for (int s = 0; s < keep; ++s) {
        glm::dvec3 n = normals[values[s].second];
        double v = values[s].first, step = 0.08;
        for (int it = 0; it < 40 && step > 1e-7; ++it) {
            const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
            glm::dvec3 t1 = a - n * (a.x * n.x + a.y * n.y + a.z * n.z);
            t1 /= std::sqrt(t1.x * t1.x + t1.y * t1.y + t1.z * t1.z);
            const glm::dvec3 t2(n.y * t1.z - n.z * t1.y, n.z * t1.x - n.x * t1.z,
                                n.x * t1.y - n.y * t1.x);
            bool moved = false;
            for (glm::dvec3 d : {t1, -t1, t2, -t2}) {
                glm::dvec3 m = n + step * d;
                m /= std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z);
                const double mv = minChannel(L, m);
                if (mv < v) {
                    v = mv;
                    n = m;
                    moved = true;
                }
            }
            if (!moved) step *= 0.5;
        }
        best = std::min(best, v);
    }
    return best;
}

WindowResult applyWindow(const RadianceSH& L, Window window) {
    WindowResult r;
    r.factors.fill(1.0);
    const int N = L.order;
    r.minIrradianceBefore = minimumIrradiance(L);
    switch (window) {
        case Window::None:
            break;
        case Window::Hann:
            for (int l = 0; l <= N; ++l) r.factors[l] = 0.5 * (1.0 + std::cos(pi * l / (N + 1)));
            break;
        case Window::Lanczos:
            for (int l = 1; l <= N; ++l) {
                const double x = pi * l / (N + 1);
                r.factors[l] = std::sin(x) / x;
            }
            break;
        case Window::Dering: {
            auto family = [&](double t) {
                std::array<double, kMaxOrder + 1> f;
                f.fill(1.0);
                for (int l = 0; l <= N; ++l) f[l] = 1.0 / (1.0 + t * l * l * (l + 1.0) * (l + 1.0));
                return f;
            };
            if (r.minIrradianceBefore >= 0.0) break;
            // Bisection on t (the minimum of E rises with t for the usual probes; the search
            // keeps the smallest t found with E >= 0).
            double lo = 0.0, hi = 1.0;
            while (minimumIrradiance(scaled(L, family(hi))) < 0.0 && hi < 1e6) hi *= 4.0;
            for (int it = 0; it < 40; ++it) {
                const double mid = 0.5 * (lo + hi);
                if (minimumIrradiance(scaled(L, family(mid))) >= 0.0)
                    hi = mid;
                else
                    lo = mid;
            }
            r.strength = hi;
            r.factors = family(hi);
            break;
        }
    }
    r.radiance = scaled(L, r.factors);
    r.minIrradianceAfter =
        window == Window::None ? r.minIrradianceBefore : minimumIrradiance(r.radiance);
    return r;
}

}  // namespace probe
