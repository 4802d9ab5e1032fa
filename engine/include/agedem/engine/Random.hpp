#pragma once
/// Portable seeded random numbers: std::mt19937_64's raw output is fixed by the standard, but
/// the std distributions are implementation-defined, so agedem maps raw bits itself.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace agedem::engine {

class PortableRng {
  public:
    explicit PortableRng(std::uint64_t seed) : m_engine(seed) {}
    /// Uniform in [0, 1): the top 53 bits of one draw.
    double uniform() { return static_cast<double>(m_engine() >> 11) * 0x1.0p-53; }
    /// Uniform in (0, 1]: never 0, safe under log().
    double uniformOpenZero() { return (static_cast<double>(m_engine() >> 11) + 1.0) * 0x1.0p-53; }
    /// Standard normal by Box-Muller (both halves used, in draw order).
    double normal() {
        if (m_hasSpare) {
            m_hasSpare = false;
            return m_spare;
        }
        const double u1 = uniformOpenZero(), u2 = uniform();
        const double r = std::sqrt(-2.0 * std::log(u1));
        m_spare = r * std::sin(2.0 * std::numbers::pi * u2);
        m_hasSpare = true;
        return r * std::cos(2.0 * std::numbers::pi * u2);
    }
    std::uint64_t raw() { return m_engine(); }

  private:
    std::mt19937_64 m_engine;
    double m_spare = 0.0;
    bool m_hasSpare = false;
};

/// Normal distribution of bond strengths, truncated below at minFraction x mean (redrawn), so
/// that no bond starts with a non-positive strength. Potyondy & Cundall 2004 draw sigma_c and
/// tau_c independently from normal distributions.
struct StrengthDistribution {
    double tensileMean = 750e6;  ///< Pa (> 0)
    double tensileStdDev = 0.0;  ///< Pa (>= 0)
    double shearMean = 750e6;    ///< Pa (> 0)
    double shearStdDev = 0.0;    ///< Pa (>= 0)
    double minFraction = 0.05;   ///< lower truncation as a fraction of the mean, in (0, 1)
    std::uint64_t seed = 1;
};

}  // namespace agedem::engine
