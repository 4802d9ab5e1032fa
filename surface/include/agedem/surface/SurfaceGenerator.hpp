#pragma once

#include <cstdint>
#include <vector>

#include <agedem/surface/HeightMap.hpp>
#include <agedem/surface/PsdParameters.hpp>
#include <agedem/surface/SelfAffinePsd.hpp>

namespace agedem::surface {

/// Synthesises periodic self-affine surfaces by the paper's recipe (section 4.2, Eqs. 8-9):
/// fixed amplitudes |h~| = sqrt(C A) on every retained mode, uniform random phases, inverse DFT.
///
/// * q = 0 carries nothing, so every surface has mean exactly 0 (the datum).
/// * Modes with |q| > q_s are zeroed (isotropic cutoff; no extra power in the square's corners).
/// * Self-conjugate modes (kx, ky in {0, n/2}) cannot carry a phase in a real field; they get
///   the full amplitude with a random sign, so the realised RMS equals the Parseval target to
///   round-off for even and odd n.
/// * Phases come from std::mt19937_64 raw output (fixed by the C++ standard) mapped to [0, 2 pi)
///   here, one draw per half-spectrum entry in row-major order (including entries that end up
///   unused), so the same seed gives the same surface on any standard library, and changing q_s
///   does not reshuffle the phases of the modes that remain.
class SurfaceGenerator {
  public:
    explicit SurfaceGenerator(const PsdParameters& params);

    [[nodiscard]] const SelfAffinePsd& psd() const { return m_psd; }
    [[nodiscard]] const PsdParameters& parameters() const { return m_psd.parameters(); }

    /// A new surface for this seed (heights in m, mean 0, RMS = rmsHeight).
    [[nodiscard]] HeightMap generate(std::uint64_t seed) const;

    /// Maps one raw 64-bit engine output to a phase in [0, 2 pi): the top 53 bits give a
    /// dyadic fraction in [0, 1) (exact in double), times 2 pi.
    [[nodiscard]] static double phaseFromRaw(std::uint64_t raw);

  private:
    SelfAffinePsd m_psd;
    /// |X_k| = sqrt(C A) / A for each half-spectrum entry ky * (n/2+1) + kx (0 when dropped);
    /// the c2r input scaled so that FFTW's unnormalised backward transform gives Eq. 9.
    std::vector<double> m_amplitude;
};

}  // namespace agedem::surface
