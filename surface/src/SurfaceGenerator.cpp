#include <agedem/surface/SurfaceGenerator.hpp>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "FftwPlan2d.hpp"
#include "GridWaves.hpp"

namespace agedem::surface {

SurfaceGenerator::SurfaceGenerator(const PsdParameters& params) : m_psd(params) {
    const PsdParameters& p = m_psd.parameters();
    const int n = p.grid;
    const int nh = n / 2 + 1;
    const double dq = detail::waveStep(p.size);
    const double area = p.size * p.size;
    m_amplitude.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(nh), 0.0);
    for (int ky = 0; ky < n; ++ky) {
        const double qy = dq * detail::signedIndex(ky, n);
        for (int kx = 0; kx < nh; ++kx) {
            const double q = std::hypot(dq * kx, qy);
            // Eq. 8: |h~| = sqrt(C A); Eq. 9 divides by A = L^2 and FFTW's c2r adds no factor.
            m_amplitude[static_cast<std::size_t>(ky) * nh + kx] =
                std::sqrt(m_psd.value(q) * area) / area;
        }
    }
}

double SurfaceGenerator::phaseFromRaw(std::uint64_t raw) {
    constexpr double kTwoPow53 = 9007199254740992.0;  // 2^53
    return 2.0 * std::numbers::pi * (static_cast<double>(raw >> 11) / kTwoPow53);
}

HeightMap SurfaceGenerator::generate(std::uint64_t seed) const {
    const PsdParameters& p = m_psd.parameters();
    const int n = p.grid;
    const int nh = n / 2 + 1;
    detail::FftwPlan2d& plan = detail::FftwPlan2d::forSize(n);
    std::complex<double>* spec = plan.spectrum();
    std::mt19937_64 engine(seed);

    for (int ky = 0; ky < n; ++ky) {
        for (int kx = 0; kx < nh; ++kx) {
            const std::size_t idx = static_cast<std::size_t>(ky) * nh + kx;
            const std::uint64_t raw = engine();  // always drawn: fixed stream layout
            const double amp = m_amplitude[idx];
            if (!detail::selfConjugateColumn(kx, n)) {
                spec[idx] = std::polar(amp, phaseFromRaw(raw));
                continue;
            }
            const int partner = (n - ky) % n;
            if (partner == ky) {
                // Self-conjugate mode: must be real; full magnitude, random sign (pitfall 4).
                spec[idx] = (raw >> 63) != 0 ? -amp : amp;
            } else if (ky < partner) {
                spec[idx] = std::polar(amp, phaseFromRaw(raw));
            }
        }
        // Partner entries (ky > n - ky) in the self-conjugate columns are filled below once the
        // lower half is set, so that the c2r input is exactly Hermitian.
    }
    for (int kx = 0; kx < nh; ++kx) {
        if (!detail::selfConjugateColumn(kx, n)) continue;
        for (int ky = 1; ky < n; ++ky) {
            const int partner = n - ky;
            if (ky > partner) {
                spec[static_cast<std::size_t>(ky) * nh + kx] =
                    std::conj(spec[static_cast<std::size_t>(partner) * nh + kx]);
            }
        }
    }

    plan.backward();
    const double* real = plan.real();
    return HeightMap(n, p.size, std::vector<double>(real, real + plan.realSize()));
}

}  // namespace agedem::surface
