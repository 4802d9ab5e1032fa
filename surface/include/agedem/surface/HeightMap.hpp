#pragma once

#include <cstddef>
#include <vector>

namespace agedem::surface {

/// A periodic n x n height field h(x, y) on the square [0, L)^2. Sample (ix, iy) sits at
/// x = ix * l, y = iy * l (l = L / n) and is stored row-major at index iy * n + ix. Heights in m.
class HeightMap {
  public:
    HeightMap() = default;
    /// n x n samples of side size (m), all zero. Throws std::invalid_argument for n < 2 or
    /// size <= 0.
    HeightMap(int n, double size);
    /// Takes heights (m, row-major, n * n values).
    HeightMap(int n, double size, std::vector<double> heights);

    [[nodiscard]] int n() const { return m_n; }
    /// Side L, m.
    [[nodiscard]] double size() const { return m_size; }
    /// Grid spacing l = L / n, m.
    [[nodiscard]] double spacing() const { return m_size / static_cast<double>(m_n); }
    [[nodiscard]] std::size_t sampleCount() const { return m_heights.size(); }

    [[nodiscard]] double at(int ix, int iy) const { return m_heights[index(ix, iy)]; }
    double& at(int ix, int iy) { return m_heights[index(ix, iy)]; }
    [[nodiscard]] const std::vector<double>& heights() const { return m_heights; }
    std::vector<double>& heights() { return m_heights; }

    /// Height (m) at any (x, y) (m) by periodic bilinear interpolation of the four surrounding
    /// samples; x and y are wrapped into [0, L). Bilinear keeps the interpolant between the
    /// sample extremes (no overshoot) and is exact at samples; it slightly smooths wavelengths
    /// near 2 l, which the carving particles (radius >> l) cannot resolve anyway.
    [[nodiscard]] double heightAt(double x, double y) const;

    /// Mean height (m) over the periodic square.
    [[nodiscard]] double mean() const;
    /// RMS height (m) about zero (the field's datum). Generated fields have mean 0.
    [[nodiscard]] double rmsAboutZero() const;

    /// Adds dz (m) to every sample.
    void shift(double dz);
    /// Multiplies every sample by factor (dimensionless).
    void scale(double factor);

  private:
    [[nodiscard]] std::size_t index(int ix, int iy) const {
        return static_cast<std::size_t>(iy) * static_cast<std::size_t>(m_n) +
               static_cast<std::size_t>(ix);
    }

    int m_n = 0;
    double m_size = 0.0;
    std::vector<double> m_heights;
};

}  // namespace agedem::surface
