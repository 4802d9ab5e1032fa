#include <agedem/surface/HeightMap.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace agedem::surface {

HeightMap::HeightMap(int n, double size) : HeightMap(n, size, {}) {}

HeightMap::HeightMap(int n, double size, std::vector<double> heights)
    : m_n(n), m_size(size), m_heights(std::move(heights)) {
    if (n < 2) throw std::invalid_argument("surface.grid: must be >= 2, got " + std::to_string(n));
    if (!(size > 0.0)) {
        throw std::invalid_argument("surface.size: must be positive (m), got " +
                                    std::to_string(size));
    }
    const std::size_t count = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    if (m_heights.empty()) m_heights.assign(count, 0.0);
    if (m_heights.size() != count) {
        throw std::invalid_argument("surface.heights: expected n*n = " + std::to_string(count) +
                                    " values, got " + std::to_string(m_heights.size()));
    }
}

double HeightMap::heightAt(double x, double y) const {
    const double l = spacing();
    // Wrap into [0, n) in grid units; the second fmod guards x = -tiny -> n exactly.
    auto wrap = [this](double u) {
        const double nn = static_cast<double>(m_n);
        double w = std::fmod(u, nn);
        if (w < 0.0) w += nn;
        if (w >= nn) w -= nn;
        return w;
    };
    const double u = wrap(x / l);
    const double v = wrap(y / l);
    const int i0 = static_cast<int>(u);
    const int j0 = static_cast<int>(v);
    const double fx = u - static_cast<double>(i0);
    const double fy = v - static_cast<double>(j0);
    const int i1 = (i0 + 1) % m_n;
    const int j1 = (j0 + 1) % m_n;
    return (1.0 - fy) * ((1.0 - fx) * at(i0, j0) + fx * at(i1, j0)) +
           fy * ((1.0 - fx) * at(i0, j1) + fx * at(i1, j1));
}

double HeightMap::mean() const {
    double sum = 0.0;
    for (double h : m_heights) sum += h;
    return sum / static_cast<double>(m_heights.size());
}

double HeightMap::rmsAboutZero() const {
    double sum = 0.0;
    for (double h : m_heights) sum += h * h;
    return std::sqrt(sum / static_cast<double>(m_heights.size()));
}

void HeightMap::shift(double dz) {
    for (double& h : m_heights) h += dz;
}

void HeightMap::scale(double factor) {
    for (double& h : m_heights) h *= factor;
}

}  // namespace agedem::surface
