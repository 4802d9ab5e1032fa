#include <agedem/surface/Statistics.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace agedem::surface {

RoughnessMeasures roughness(const HeightMap& map) {
    const int n = map.n();
    const double l = map.spacing();
    const auto count = static_cast<double>(map.sampleCount());
    RoughnessMeasures r;
    r.mean = map.mean();
    r.min = *std::min_element(map.heights().begin(), map.heights().end());
    r.max = *std::max_element(map.heights().begin(), map.heights().end());
    double m2 = 0.0, m3 = 0.0, m4 = 0.0, slope2 = 0.0, lap2 = 0.0;
    for (int iy = 0; iy < n; ++iy) {
        const int yp = (iy + 1) % n;
        const int ym = (iy + n - 1) % n;
        for (int ix = 0; ix < n; ++ix) {
            const int xp = (ix + 1) % n;
            const int xm = (ix + n - 1) % n;
            const double h = map.at(ix, iy);
            const double d = h - r.mean;
            m2 += d * d;
            m3 += d * d * d;
            m4 += d * d * d * d;
            // Forward differences: spectral symbol 2 sin(q l / 2) / l per direction.
            const double gx = (map.at(xp, iy) - h) / l;
            const double gy = (map.at(ix, yp) - h) / l;
            slope2 += gx * gx + gy * gy;
            const double lap =
                (map.at(xp, iy) + map.at(xm, iy) + map.at(ix, yp) + map.at(ix, ym) - 4.0 * h) /
                (l * l);
            lap2 += lap * lap;
        }
    }
    m2 /= count;
    r.rms = std::sqrt(m2);
    r.skewness = m2 > 0.0 ? m3 / count / std::pow(m2, 1.5) : 0.0;
    r.kurtosis = m2 > 0.0 ? m4 / count / (m2 * m2) : 0.0;
    r.rmsSlope = std::sqrt(slope2 / count);
    r.rmsLaplacian = std::sqrt(lap2 / count);
    return r;
}

BearingAreaCurve bearingAreaCurve(const HeightMap& map, int levels) {
    if (levels < 2) {
        throw std::invalid_argument("surface.bac_levels: must be >= 2, got " +
                                    std::to_string(levels));
    }
    const auto [loIt, hiIt] = std::minmax_element(map.heights().begin(), map.heights().end());
    const double lo = *loIt;
    const double hi = *hiIt;
    // The last level is exactly the maximum, so its fraction above is exactly 0.
    auto level = [&](int i) { return (i == levels - 1) ? hi : lo + (hi - lo) * i / (levels - 1); };
    // O(N) instead of a sort: bucket each sample by how many levels lie strictly below it
    // (first guess from the uniform spacing, then corrected against the exact level values so
    // the counts equal count(h > z_i) bit for bit).
    std::vector<double> exceeds(static_cast<std::size_t>(levels) + 1, 0.0);
    const double inv = hi > lo ? (levels - 1) / (hi - lo) : 0.0;
    for (double h : map.heights()) {
        int g = std::clamp(static_cast<int>((h - lo) * inv), 0, levels - 1);
        while (g + 1 < levels && level(g + 1) < h) ++g;
        while (g >= 0 && level(g) >= h) --g;
        exceeds[static_cast<std::size_t>(g + 1)] += 1.0;  // levels 0..g are below h
    }
    const auto total = static_cast<double>(map.sampleCount());
    BearingAreaCurve bac;
    double above = total;  // samples exceeding level i = those exceeding more than i levels
    for (int i = 0; i < levels; ++i) {
        above -= exceeds[static_cast<std::size_t>(i)];
        bac.z.push_back(level(i));
        bac.fractionAbove.push_back(above / total);
    }
    return bac;
}

double fractionAbove(const HeightMap& map, double z) {
    const auto above =
        std::count_if(map.heights().begin(), map.heights().end(), [z](double h) { return h > z; });
    return static_cast<double>(above) / static_cast<double>(map.sampleCount());
}

double levelWithFractionAbove(const HeightMap& map, double fraction) {
    if (!(fraction > 0.0 && fraction < 1.0)) {
        throw std::invalid_argument("surface.upper_fraction: must be in (0, 1), got " +
                                    std::to_string(fraction));
    }
    std::vector<double> h = map.heights();
    auto k = static_cast<std::size_t>(std::floor((1.0 - fraction) * static_cast<double>(h.size())));
    k = std::min(k, h.size() - 1);
    std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(k), h.end());
    return h[k];
}

HeightMap upperProfile(const HeightMap& map, double fraction, double* cutLevel) {
    const double zc = levelWithFractionAbove(map, fraction);
    if (cutLevel != nullptr) *cutLevel = zc;
    HeightMap out = map;
    for (double& h : out.heights()) h = std::max(h, zc) - zc;
    return out;
}

CropStatistics cropStatistics(const HeightMap& map, double cx, double cy, double radius) {
    if (!(radius > 0.0)) {
        throw std::invalid_argument("surface.crop_radius: must be positive (m), got " +
                                    std::to_string(radius));
    }
    const int n = map.n();
    const double l = map.spacing();
    const double size = map.size();
    auto minImage = [size](double d) { return d - size * std::round(d / size); };
    CropStatistics s;
    s.centreX = cx;
    s.centreY = cy;
    s.radius = radius;
    s.min = HUGE_VAL;
    s.max = -HUGE_VAL;
    double sum = 0.0, sum2 = 0.0;
    std::vector<double> inside;
    for (int iy = 0; iy < n; ++iy) {
        const double dy = minImage(iy * l - cy);
        for (int ix = 0; ix < n; ++ix) {
            const double dx = minImage(ix * l - cx);
            if (dx * dx + dy * dy > radius * radius) continue;
            const double h = map.at(ix, iy);
            inside.push_back(h);
            sum += h;
            sum2 += h * h;
            s.min = std::min(s.min, h);
            s.max = std::max(s.max, h);
        }
    }
    if (inside.empty()) throw std::invalid_argument("surface.crop_radius: no sample inside");
    s.samples = static_cast<double>(inside.size());
    s.mean = sum / s.samples;
    s.rmsAboutDatum = std::sqrt(sum2 / s.samples);
    double m2 = 0.0, m3 = 0.0;
    for (double h : inside) {
        const double d = h - s.mean;
        m2 += d * d;
        m3 += d * d * d;
    }
    m2 /= s.samples;
    s.rms = std::sqrt(m2);
    s.skewness = m2 > 0.0 ? m3 / s.samples / std::pow(m2, 1.5) : 0.0;
    return s;
}

double matchCropRms(HeightMap& map, double cx, double cy, double radius, double targetRms) {
    if (!(targetRms > 0.0)) {
        throw std::invalid_argument("surface.rms: must be positive (m), got " +
                                    std::to_string(targetRms));
    }
    const CropStatistics s = cropStatistics(map, cx, cy, radius);
    if (!(s.rms > 0.0)) throw std::invalid_argument("surface.crop_radius: crop is flat");
    const double factor = targetRms / s.rms;
    map.scale(factor);
    map.shift(-s.mean * factor);
    return factor;
}

}  // namespace agedem::surface
