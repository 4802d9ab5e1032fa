#pragma once

#include <cstdint>

namespace agedem::surface {

/// Parameters of an isotropic self-affine PSD with roll-off on a periodic n x n square
/// (paper section 4.2, Eq. 6 with a plateau below q_r). PSD convention: Jacobs, Junge &
/// Pastewka 2017 (h~ = l^2 sum h e^{-iq.x}, C = |h~|^2 / A), so C has units m^4 and C0 has
/// units m^(2 - 2H). Persson's / Kanafi's convention differs by (2 pi)^2.
struct PsdParameters {
    double hurst = 0.8;         ///< Hurst exponent H, dimensionless, in (0, 1].
    double rollOff = 0.5e6;     ///< Roll-off wavevector q_r, 1/m (C is flat for 0 < q < q_r).
    double shortCutoff = 0.0;   ///< Short-wavelength cutoff q_s, 1/m; 0 = grid Nyquist pi/l.
    double rmsHeight = 621e-9;  ///< RMS height target of the periodic field, m.
    double size = 50e-6;        ///< Side L of the periodic square, m.
    int grid = 512;             ///< Grid points per side n (>= 2; odd sizes allowed).

    /// Grid spacing l = L / n, m.
    [[nodiscard]] double spacing() const { return size / static_cast<double>(grid); }
    /// Nyquist wavevector pi / l, 1/m (the largest wavevector the grid represents; the paper's
    /// text says 2 pi / l, which is the sampling wavevector, not the Nyquist).
    [[nodiscard]] double nyquist() const;
    /// q_s actually used: shortCutoff, or the Nyquist when shortCutoff == 0, 1/m.
    [[nodiscard]] double effectiveShortCutoff() const;
    /// Throws std::invalid_argument naming the offending parameter ("surface.hurst: ...").
    void validate() const;
};

}  // namespace agedem::surface
