#include <agedem/corrosion/Oracles.hpp>
#include <agedem/engine/ParallelBond.hpp>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace agedem::corrosion::oracle {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Adaptive 61-point Gauss-Kronrod of a bounded, smooth integrand on [a, b].
template <class F>
double integrate(F f, double a, double b) {
    if (!(b > a)) return 0.0;
    double error = 0.0;
    return boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, a, b, 12, 1e-13,
                                                                         &error);
}

/// exp(logT) with the clamping of CorrosionLaw::timeToShrink: never NaN, +inf on overflow.
double timeFromLog(double logT) {
    if (std::isnan(logT) || logT > 709.0) return kInf;
    return std::exp(logT);
}

}  // namespace

double constantStressTimeToFailure(const CorrosionLaw& law, double d0, double sigma,
                                   double sigmaC) {
    // docs/physics.md, "Analytic oracles": t_f = D0 (1 - lambda_imp) / (beta1 exp(beta2
    // sigma/sigma_c)), paper Eq. 1 at constant stress until implosion.
    if (sigma >= sigmaC) return 0.0;
    return law.timeToShrink(d0 * (1.0 - law.implosionFraction), sigma, sigmaC);
}

double logPowerIntegral(double beta2, double p, double a, double b) {
    if (!(b > a)) return -kInf;
    // Integrand increasing in x: scale by its maximum exp(-beta2/b^p) and combine in log space
    // (docs/physics.md, "Analytic oracles"), so beta2 = 100 neither underflows nor overflows.
    const double logMax = -beta2 / std::pow(b, p);
    const double scaled = integrate(
        [&](double x) { return std::exp(beta2 / std::pow(b, p) - beta2 / std::pow(x, p)); }, a, b);
    return logMax + std::log(scaled);
}

double axialForceIntegral(double beta2, double stressRatio) {
    return std::exp(logPowerIntegral(beta2, 2.0, 1.0, std::sqrt(1.0 / stressRatio)));
}

double bendingMomentIntegral(double beta2, double stressRatio) {
    return std::exp(logPowerIntegral(beta2, 3.0, 1.0, std::cbrt(1.0 / stressRatio)));
}

namespace {

/// t_f = (D_f/beta1) Integral_{max(1, lambda x0)}^{x0} exp(-beta2/x^p) dx with the checks on
/// activation and immediate failure; sigma0 = sigma_c / x0^p.
double powerLawTimeToFailure(const CorrosionLaw& law, double d0, double dF, double p,
                             double sigmaC) {
    const double x0 = d0 / dF;
    const double sigma0 = sigmaC / std::pow(x0, p);
    if (sigma0 >= sigmaC) return 0.0;
    if (!law.isActive(sigma0)) return kInf;
    const double lower = std::max(1.0, law.implosionFraction * x0);
    return timeFromLog(std::log(dF / law.beta1) + logPowerIntegral(law.beta2, p, lower, x0));
}

}  // namespace

double axialForceTimeToFailure(const CorrosionLaw& law, double d0, double force, double sigmaC) {
    if (!(force > 0.0)) throw engine::ParameterError("oracle: axial force must be > 0 (N)");
    const double dF = std::sqrt(4.0 * force / (std::numbers::pi * sigmaC));
    return powerLawTimeToFailure(law, d0, dF, 2.0, sigmaC);
}

double bendingMomentTimeToFailure(const CorrosionLaw& law, double d0, double moment,
                                  double sigmaC) {
    if (!(moment > 0.0)) throw engine::ParameterError("oracle: bending moment must be > 0 (N m)");
    const double dF = std::cbrt(32.0 * moment / (std::numbers::pi * sigmaC));
    return powerLawTimeToFailure(law, d0, dF, 3.0, sigmaC);
}

double frozenLoadTimeToFailure(const CorrosionLaw& law, double d, double d0, double sigmaC,
                               double tauC, double fn, double fs, double mt, double mb) {
    auto stress = [&](double dd) {
        return engine::pbond::stressFromLoads(fn, std::abs(fs), std::abs(mt), std::abs(mb),
                                              0.5 * dd);
    };
    auto margin = [&](double dd) {
        const engine::pbond::Stress s = stress(dd);
        return std::max(s.sigma / sigmaC, s.tau / tauC);
    };
    const double dImp = law.implosionFraction * d0;
    if (d <= dImp || margin(d) >= 1.0) return 0.0;
    if (!law.isActive(stress(d).sigma)) return kInf;
    // Limit diameter: largest D in [dImp, d] with margin(D) = 1 (margin rises as D falls).
    double dEnd = dImp;
    if (margin(dImp) >= 1.0) {
        double lo = dImp, hi = d;  // margin(lo) >= 1 > margin(hi)
        for (int k = 0; k < 200 && hi - lo > 1e-17 * hi; ++k) {
            const double mid = 0.5 * (lo + hi);
            (margin(mid) >= 1.0 ? lo : hi) = mid;
        }
        dEnd = 0.5 * (lo + hi);
    }
    // t = Integral_{dEnd}^{d} dD / rate(sigma(D)), scaled by the largest rate (at dEnd).
    const double logRateMax = law.logRate(stress(dEnd).sigma, sigmaC);
    const double scaled = integrate(
        [&](double dd) { return std::exp(logRateMax - law.logRate(stress(dd).sigma, sigmaC)); },
        dEnd, d);
    return timeFromLog(std::log(scaled) - logRateMax);
}

}  // namespace agedem::corrosion::oracle
