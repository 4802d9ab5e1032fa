#pragma once

#include <agedem/surface/PsdParameters.hpp>

namespace agedem::surface {

/// The model PSD C(q) = C_r for 0 < q < q_r, C0 q^(-2-2H) for q_r <= q <= q_s, 0 otherwise
/// (paper Eq. 6 plus roll-off), with C_r = C0 q_r^(-2-2H). C0 is fixed by the *discrete*
/// Parseval sum over the grid's wavevectors (paper Eq. 7), q = 0 excluded, so that a surface
/// with |h~|^2 = C A on every mode has exactly the target RMS (reference pitfalls 1 and 5).
class SelfAffinePsd {
  public:
    explicit SelfAffinePsd(const PsdParameters& params);

    [[nodiscard]] const PsdParameters& parameters() const { return m_params; }
    /// C0 of Eq. 6 in the Jacobs convention, m^(2-2H).
    [[nodiscard]] double c0() const { return m_c0; }
    /// Plateau value C_r = C0 q_r^(-2-2H), m^4.
    [[nodiscard]] double plateau() const;
    /// q_s used for the isotropic cutoff, 1/m.
    [[nodiscard]] double shortCutoff() const { return m_qs; }
    /// Largest |q| of a retained grid mode, 1/m (<= q_s).
    [[nodiscard]] double realisedShortCutoff() const { return m_realisedQs; }
    /// Model PSD at wavevector magnitude q (1/m), m^4. Returns 0 for q = 0 and q > q_s.
    [[nodiscard]] double value(double q) const;
    /// Shape f(q) = C(q) / C0, m^(2+2H).
    [[nodiscard]] double shape(double q) const;
    /// True when a mode of magnitude q (1/m) is retained (0 < q <= q_s, relative slack 1e-12 so
    /// the Nyquist mode survives round-off when q_s = pi / l).
    [[nodiscard]] bool retains(double q) const;

    /// Discrete variance (1/A) sum_q C(q) over the grid, m^2 (equals rmsHeight^2 by construction).
    [[nodiscard]] double discreteVariance() const;
    /// Discrete mean squared slope (1/A) sum_q q^2 C(q), dimensionless.
    [[nodiscard]] double discreteMeanSquareSlope() const;
    /// Closed-form continuum variance with lower cutoff qL (1/m), m^2:
    /// h_rms^2 = (C_r q_r^2 / 4 pi)[1 - (qL/q_r)^2 + (1/H)(1 - (q_s/q_r)^(-2H))] (surface.md 3).
    [[nodiscard]] double continuumVariance(double qL) const;
    /// Closed-form continuum mean squared slope with lower cutoff qL (1/m), dimensionless:
    /// (C_r/2pi)(q_r^4 - qL^4)/4 + (C0/2pi)(q_s^(2-2H) - q_r^(2-2H))/(2-2H) (surface.md 3).
    [[nodiscard]] double continuumMeanSquareSlope(double qL) const;

  private:
    PsdParameters m_params;
    double m_qs = 0.0;
    double m_c0 = 0.0;
    double m_realisedQs = 0.0;
};

}  // namespace agedem::surface
