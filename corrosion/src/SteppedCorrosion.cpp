#include <agedem/corrosion/SteppedCorrosion.hpp>
#include <agedem/engine/ParallelBond.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace agedem::corrosion {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

CorrosionStepOutcome stepCorrosion(const CorrosionLaw& law, double dt, std::span<double> radius,
                                   std::span<const double> radius0, std::span<const double> sigma,
                                   std::span<const double> sigmaC,
                                   std::span<const std::uint8_t> intact, std::span<double> beta) {
    if (!(dt >= 0.0) || !std::isfinite(dt))
        throw engine::ParameterError("corrosion.stepCorrosion: dt must be finite and >= 0 (s)");
    const std::size_t n = radius.size();
    if (radius0.size() != n || sigma.size() != n || sigmaC.size() != n || intact.size() != n ||
        (!beta.empty() && beta.size() != n))
        throw engine::ParameterError("corrosion.stepCorrosion: array sizes differ");
    CorrosionStepOutcome out;
    for (std::size_t b = 0; b < n; ++b) {
        if (!beta.empty()) beta[b] = 1.0;
        if (!intact[b] || !law.isActive(sigma[b])) continue;
        // docs/physics.md, "PSC step control": beta = (Rb - gamma dt/2)/Rb with
        // gamma = beta1 exp(beta2 sigma/sigma_c) = |dD/dt| (paper Eq. 1); Rb moves at gamma/2.
        const double gamma = law.rate(sigma[b], sigmaC[b]);
        const double rb = radius[b];
        const double shrink = 0.5 * gamma * dt;
        const double factor = shrink >= rb ? 0.0 : (rb - shrink) / rb;
        radius[b] = factor * rb;
        if (!beta.empty()) beta[b] = factor;
        ++out.corroded;
        if (radius[b] < law.implosionFraction * radius0[b])
            out.imploded.push_back(static_cast<engine::BondIndex>(b));
    }
    return out;
}

double pscTimeToFailureEstimate(const CorrosionLaw& law, double radius, double radius0,
                                double sigmaC, double tauC, double fn, double fs, double mt,
                                double mb) {
    auto stress = [&](double rb) {
        return engine::pbond::stressFromLoads(fn, std::abs(fs), std::abs(mt), std::abs(mb), rb);
    };
    auto met = [&](double rb) {
        const engine::pbond::Stress s = stress(rb);
        return s.sigma >= sigmaC || s.tau >= tauC;
    };
    const double rImp = law.implosionFraction * radius0;
    const double sigma = stress(radius).sigma;
    if (radius <= rImp || met(radius)) return 0.0;
    if (!law.isActive(sigma)) return kInf;
    double rStar = rImp;
    if (met(rImp)) {
        double lo = rImp, hi = radius;  // met(lo), !met(hi)
        for (int k = 0; k < 100 && hi - lo > 1e-15 * hi; ++k) {
            const double mid = 0.5 * (lo + hi);
            (met(mid) ? lo : hi) = mid;
        }
        rStar = hi;
    }
    // Rb falls at gamma/2; (radius - r*) in radius = 2 (radius - r*) in diameter.
    return law.timeToShrink(2.0 * (radius - rStar), sigma, sigmaC);
}

double pscAutomaticStep(const CorrosionLaw& law, std::span<const double> radius,
                        std::span<const double> radius0, std::span<const double> sigmaC,
                        std::span<const double> tauC, std::span<const std::uint8_t> intact,
                        const FrozenLoad& loads, double fraction) {
    const std::size_t n = radius.size();
    if (radius0.size() != n || sigmaC.size() != n || tauC.size() != n || intact.size() != n ||
        loads.size() != n)
        throw engine::ParameterError("corrosion.pscAutomaticStep: array sizes differ");
    double tMin = kInf;
    for (std::size_t b = 0; b < n; ++b) {
        if (!intact[b]) continue;
        tMin = std::min(
            tMin, pscTimeToFailureEstimate(law, radius[b], radius0[b], sigmaC[b], tauC[b],
                                           loads.fn[b], loads.fs[b], loads.mt[b], loads.mb[b]));
    }
    return fraction * tMin;
}

}  // namespace agedem::corrosion
