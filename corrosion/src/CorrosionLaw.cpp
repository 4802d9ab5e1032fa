#include <agedem/corrosion/CorrosionLaw.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace agedem::corrosion {

namespace {

[[noreturn]] void fail(const char* name, const char* what, double value) {
    std::ostringstream os;
    os << "corrosion." << name << ": " << what << ", got " << value;
    throw engine::ParameterError(os.str());
}

}  // namespace

void CorrosionLaw::validate() const {
    if (!(std::isfinite(beta1) && beta1 > 0.0)) fail("beta1", "must be > 0 (m/s)", beta1);
    if (!(std::isfinite(beta2) && beta2 >= 0.0)) fail("beta2", "must be >= 0", beta2);
    if (!std::isfinite(activationStress))
        fail("activationStress", "must be finite (Pa)", activationStress);
    if (activationStress < 0.0 && !allowNegativeActivation)
        fail("activationStress",
             "must be >= 0 (Pa; a negative value corrodes bonds in compression: set "
             "allow_negative_activation = true to ask for it)",
             activationStress);
    if (!(implosionFraction > 0.0 && implosionFraction < 1.0))
        fail("implosionFraction", "must be in (0, 1)", implosionFraction);
}

double clampedExp(double x) {
    // log(DBL_MAX) = 709.78; anything above saturates instead of returning inf.
    constexpr double kLogMax = 709.0;
    if (std::isnan(x)) return std::numeric_limits<double>::max();
    if (x >= kLogMax) return std::numeric_limits<double>::max();
    return std::exp(x);
}

double CorrosionLaw::logRate(double sigma, double sigmaC) const {
    // Paper Eq. 1 in log space, log(beta1 exp(beta2 sigma/sigma_c)), so that it never overflows.
    return std::log(beta1) + beta2 * (sigma / sigmaC);
}

double CorrosionLaw::rate(double sigma, double sigmaC) const {
    if (!isActive(sigma)) return 0.0;
    return clampedExp(logRate(sigma, sigmaC));
}

double CorrosionLaw::timeToShrink(double deltaD, double sigma, double sigmaC) const {
    if (!(deltaD > 0.0)) return 0.0;
    if (!isActive(sigma)) return std::numeric_limits<double>::infinity();
    const double logT = std::log(deltaD) - logRate(sigma, sigmaC);
    if (std::isnan(logT)) return std::numeric_limits<double>::infinity();
    if (logT > 709.0) return std::numeric_limits<double>::infinity();
    return std::exp(logT);
}

}  // namespace agedem::corrosion
