#pragma once

#include <cstddef>
#include <vector>

#include <agedem/surface/HeightMap.hpp>

namespace agedem::surface {

/// Radial (isotropic) PSD in logarithmic bins. Each bin averages C over the full-spectrum modes
/// whose |q| falls in [edge_i, edge_{i+1}); empty bins are left out.
struct RadialPsd {
    std::vector<double> q;      ///< mean |q| of the modes in the bin, 1/m
    std::vector<double> psd;    ///< mean C of the modes in the bin, m^4 (Jacobs convention)
    std::vector<double> modes;  ///< number of full-spectrum modes in the bin
};

/// Which modes a radial average or fit uses.
struct SpectrumWindow {
    double qMin = 0.0;      ///< smallest |q|, 1/m; 0 = 2 pi / L
    double qMax = 0.0;      ///< largest |q|, 1/m; 0 = the grid corner sqrt(2) pi / l
    double angleMin = 0.0;  ///< direction sector [angleMin, angleMax) of atan2(qy, qx) folded
    double angleMax = 0.0;  ///<   into [0, pi), rad; angleMax <= angleMin means all directions
};

/// Result of fitting C(q) = C0 q^(-2-2H) over a window.
struct PsdFit {
    double hurst = 0.0;  ///< fitted H, dimensionless
    double c0 = 0.0;     ///< fitted C0, m^(2-2H) (Jacobs convention)
    double modes = 0.0;  ///< full-spectrum modes used
};

/// The 2D PSD C(q) = |h~(q)|^2 / A of a height map (paper Eqs. 4-5, Jacobs convention), from
/// one FFTW r2c transform (plan reused per grid size). q = 0 is ignored everywhere.
class PowerSpectrum {
  public:
    explicit PowerSpectrum(const HeightMap& map);

    [[nodiscard]] int n() const { return m_n; }
    /// Side L, m.
    [[nodiscard]] double size() const { return m_size; }
    /// C (m^4) of half-spectrum entry (kx in [0, n/2], ky in [0, n)); it also stands for the
    /// conjugate mode (-kx, -ky).
    [[nodiscard]] double at(int kx, int ky) const;
    /// Wavevector components (1/m) of half-spectrum entry (kx, ky).
    [[nodiscard]] double qx(int kx) const;
    [[nodiscard]] double qy(int ky) const;

    /// (1/A) sum_q C: variance about the mean, m^2 (Parseval, paper Eq. 7).
    [[nodiscard]] double variance() const;
    /// (1/A) sum_q q^2 C: mean squared slope, continuum derivative, dimensionless.
    [[nodiscard]] double meanSquareSlope() const;
    /// (1/A) sum_q |D(q)|^2 C with the forward-difference symbol |D|^2 = (4/l^2) sum
    /// sin^2(q_i l / 2): what the real-space stencil of rmsSlope() sees, dimensionless.
    [[nodiscard]] double meanSquareSlopeStencil() const;
    /// (1/A) sum_q q^4 C: mean squared Laplacian, 1/m^2.
    [[nodiscard]] double meanSquareLaplacian() const;
    /// (1/A) sum_q |D|^4 C: the 5-point-Laplacian counterpart of the above, 1/m^2.
    [[nodiscard]] double meanSquareLaplacianStencil() const;

    /// Radial average in `bins` logarithmic bins over the window.
    [[nodiscard]] RadialPsd radial(int bins, const SpectrumWindow& window = {}) const;

    /// Fit of C0 q^(-2-2H) to the individual modes in the window (no binning): H from the
    /// least-squares slope of ln C against ln q, then C0 = sum C / sum q^(-2-2H). For fixed
    /// amplitudes (this module's surfaces) both are exact to round-off; for random (Gaussian)
    /// amplitudes the slope stays unbiased because ln of an exponential variate has a constant
    /// offset, and the ratio estimator keeps C0 unbiased (a log-space C0 would be e^-gamma low).
    /// Throws std::invalid_argument if fewer than two distinct |q| are in the window.
    [[nodiscard]] PsdFit fit(const SpectrumWindow& window) const;

  private:
    template <typename Fn>
    void forEachMode(const SpectrumWindow& window, Fn fn) const;

    int m_n = 0;
    double m_size = 0.0;
    std::vector<double> m_psd;  // half spectrum, index ky * (n/2+1) + kx
};

}  // namespace agedem::surface
