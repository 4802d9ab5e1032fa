#include <agedem/surface/Carving.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace agedem::surface {

namespace {

/// Footprint point of the WholeParticleBelow rule: offset (dx, dy) and cap height, all in m.
struct FootprintPoint {
    double dx;
    double dy;
    double cap;  // sqrt(r^2 - rho^2): height of the sphere surface above its centre
};

/// Polar sample set of a footprint of radius r (m) over a surface of grid spacing l (m): the
/// centre plus rings at rho = k delta up to rho = r and, on each ring, directions with arc
/// spacing <= delta, where delta = min(r, l) / 8 (see CarveRule::WholeParticleBelow).
std::vector<FootprintPoint> footprint(double r, double l) {
    const double delta = std::min(r, l) / 8.0;
    const int rings = std::max(3, static_cast<int>(std::ceil(r / delta)));
    std::vector<FootprintPoint> pts{{0.0, 0.0, r}};
    for (int k = 1; k <= rings; ++k) {
        const double rho = r * k / rings;
        const double cap = std::sqrt(std::max(0.0, r * r - rho * rho));
        const int directions =
            std::max(8, static_cast<int>(std::ceil(2.0 * std::numbers::pi * rho / delta)));
        for (int j = 0; j < directions; ++j) {
            const double a = 2.0 * std::numbers::pi * j / directions;
            pts.push_back({rho * std::cos(a), rho * std::sin(a), cap});
        }
    }
    return pts;
}

}  // namespace

double surfaceHeightAt(const HeightMap& map, const CarveOptions& options, double x, double y) {
    const double half = 0.5 * map.size();
    return options.datumZ +
           map.heightAt(x - options.mapCentreX + half, y - options.mapCentreY + half);
}

CarveResult carveParticles(std::span<const double> x, std::span<const double> y,
                           std::span<const double> z, std::span<const double> r,
                           const HeightMap& map, const CarveOptions& options) {
    const std::size_t count = x.size();
    if (y.size() != count) throw std::invalid_argument("carve.y: length differs from carve.x");
    if (z.size() != count) throw std::invalid_argument("carve.z: length differs from carve.x");
    if (r.size() != count) throw std::invalid_argument("carve.r: length differs from carve.x");
    double rMin = HUGE_VAL, rMax = 0.0, rhoMax = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
        if (!(r[i] > 0.0)) {
            throw std::invalid_argument("carve.r: radius must be positive (m), got " +
                                        std::to_string(r[i]) + " at index " + std::to_string(i));
        }
        rMin = std::min(rMin, r[i]);
        rMax = std::max(rMax, r[i]);
        rhoMax = std::max(rhoMax, std::hypot(x[i] - options.mapCentreX, y[i] - options.mapCentreY));
    }
    if (options.sampleSpacing < 0.0) {
        throw std::invalid_argument("carve.sample_spacing: must be >= 0 (m)");
    }
    if (options.sampleRadius < 0.0)
        throw std::invalid_argument("carve.sample_radius: must be >= 0 (m)");

    CarveResult out;
    out.keep.assign(count, 0);
    const double lowest =
        options.datumZ + *std::min_element(map.heights().begin(), map.heights().end());
    double cachedRadius = -1.0;
    std::vector<FootprintPoint> pts;
    for (std::size_t i = 0; i < count; ++i) {
        bool keep = z[i] <= surfaceHeightAt(map, options, x[i], y[i]);
        if (keep && options.rule == CarveRule::WholeParticleBelow && z[i] + r[i] > lowest) {
            // Particles whose top is below the lowest surface point skip the footprint test
            // (bilinear S never goes below the lowest sample).
            if (r[i] != cachedRadius) {
                pts = footprint(r[i], map.spacing());
                cachedRadius = r[i];
            }
            for (const FootprintPoint& p : pts) {
                const double s = surfaceHeightAt(map, options, x[i] + p.dx, y[i] + p.dy);
                if (z[i] + p.cap > s) {
                    keep = false;
                    break;
                }
            }
        }
        out.keep[i] = keep ? 1 : 0;
        if (keep) ++out.kept;
    }
    out.removed = count - out.kept;
    if (count == 0) return out;

    // Top envelope of the kept particles on a square sample grid centred on the map centre.
    const double ds = options.sampleSpacing > 0.0 ? options.sampleSpacing : 0.5 * rMin;
    double radius = options.sampleRadius;
    if (radius == 0.0) radius = rhoMax - 2.0 * rMax;
    if (!(radius > 0.0)) radius = std::max(rhoMax, rMax);
    out.sampleSpacing = ds;
    out.sampleRadius = radius;
    const int half = static_cast<int>(std::floor(radius / ds));
    const int side = 2 * half + 1;
    std::vector<double> envelope(static_cast<std::size_t>(side) * static_cast<std::size_t>(side),
                                 -HUGE_VAL);
    auto cell = [&](int ix, int iy) -> double& {
        return envelope[static_cast<std::size_t>(iy + half) * static_cast<std::size_t>(side) +
                        static_cast<std::size_t>(ix + half)];
    };
    for (std::size_t i = 0; i < count; ++i) {
        if (out.keep[i] == 0) continue;
        const double px = x[i] - options.mapCentreX;
        const double py = y[i] - options.mapCentreY;
        const int x0 = std::max(-half, static_cast<int>(std::ceil((px - r[i]) / ds)));
        const int x1 = std::min(half, static_cast<int>(std::floor((px + r[i]) / ds)));
        const int y0 = std::max(-half, static_cast<int>(std::ceil((py - r[i]) / ds)));
        const int y1 = std::min(half, static_cast<int>(std::floor((py + r[i]) / ds)));
        for (int iy = y0; iy <= y1; ++iy) {
            const double dy = iy * ds - py;
            for (int ix = x0; ix <= x1; ++ix) {
                const double dx = ix * ds - px;
                const double d2 = r[i] * r[i] - dx * dx - dy * dy;
                if (d2 < 0.0) continue;
                double& e = cell(ix, iy);
                e = std::max(e, z[i] + std::sqrt(d2));
            }
        }
    }
    // Two passes (means, then centred moments): world z can be >> the RMS.
    std::vector<double> es, ss;
    for (int iy = -half; iy <= half; ++iy) {
        for (int ix = -half; ix <= half; ++ix) {
            const double sx = ix * ds;
            const double sy = iy * ds;
            if (sx * sx + sy * sy > radius * radius) continue;
            const double e = cell(ix, iy);
            if (e == -HUGE_VAL) {
                ++out.uncoveredSamples;
                continue;
            }
            es.push_back(e);
            ss.push_back(
                surfaceHeightAt(map, options, sx + options.mapCentreX, sy + options.mapCentreY));
        }
    }
    out.samples = es.size();
    if (out.samples > 0) {
        const auto m = static_cast<double>(out.samples);
        double sumE = 0.0, sumS = 0.0;
        for (std::size_t k = 0; k < es.size(); ++k) {
            sumE += es[k];
            sumS += ss[k];
        }
        out.envelopeMean = sumE / m;
        out.surfaceMean = sumS / m;
        double ve = 0.0, vs = 0.0, cov = 0.0;
        for (std::size_t k = 0; k < es.size(); ++k) {
            const double de = es[k] - out.envelopeMean;
            const double dsv = ss[k] - out.surfaceMean;
            ve += de * de;
            vs += dsv * dsv;
            cov += de * dsv;
        }
        out.envelopeRms = std::sqrt(ve / m);
        out.surfaceRms = std::sqrt(vs / m);
        out.correlation = (ve > 0.0 && vs > 0.0) ? cov / std::sqrt(ve * vs) : 0.0;
    }
    return out;
}

}  // namespace agedem::surface
