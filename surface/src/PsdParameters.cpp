#include <agedem/surface/PsdParameters.hpp>

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace agedem::surface {

namespace {
[[noreturn]] void reject(const std::string& name, const std::string& rule, double value) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "surface." << name << ": " << rule << ", got " << value;
    throw std::invalid_argument(msg.str());
}
}  // namespace

double PsdParameters::nyquist() const {
    return std::numbers::pi / spacing();
}

double PsdParameters::effectiveShortCutoff() const {
    return shortCutoff == 0.0 ? nyquist() : shortCutoff;
}

void PsdParameters::validate() const {
    if (!(hurst > 0.0 && hurst <= 1.0)) reject("hurst", "must be in (0, 1]", hurst);
    if (!(rmsHeight > 0.0) || !std::isfinite(rmsHeight)) {
        reject("rms", "must be positive and finite (m)", rmsHeight);
    }
    if (!(size > 0.0) || !std::isfinite(size))
        reject("size", "must be positive and finite (m)", size);
    if (grid < 2) reject("grid", "must be >= 2", static_cast<double>(grid));
    if (!(rollOff > 0.0) || !std::isfinite(rollOff)) {
        reject("rolloff", "must be positive and finite (1/m)", rollOff);
    }
    if (shortCutoff < 0.0 || !std::isfinite(shortCutoff)) {
        reject("qs", "must be positive (1/m), or 0 for the grid Nyquist pi/l", shortCutoff);
    }
    const double qs = effectiveShortCutoff();
    if (!(qs > rollOff)) {
        std::ostringstream rule;
        rule.precision(6);
        rule << "must exceed the roll-off q_r = " << rollOff << " 1/m";
        reject("qs", rule.str(), qs);
    }
    // Allow round-off slack so that q_s = pi / l given explicitly is accepted.
    if (qs > nyquist() * (1.0 + 1e-12)) {
        std::ostringstream rule;
        rule.precision(6);
        rule << "must not exceed the grid Nyquist pi/l = " << nyquist() << " 1/m";
        reject("qs", rule.str(), qs);
    }
    if (qs < 2.0 * std::numbers::pi / size * (1.0 - 1e-12)) {
        std::ostringstream rule;
        rule.precision(6);
        rule << "must be at least the smallest wavevector 2 pi / L = "
             << 2.0 * std::numbers::pi / size << " 1/m";
        reject("qs", rule.str(), qs);
    }
}

}  // namespace agedem::surface
