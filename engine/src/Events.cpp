#include <agedem/engine/Events.hpp>

namespace agedem::engine {

std::string_view toString(FailureCause c) {
    switch (c) {
        case FailureCause::Tension:
            return "tension";
        case FailureCause::Shear:
            return "shear";
        case FailureCause::StressCorrosion:
            return "stress_corrosion";
        case FailureCause::Implosion:
            return "implosion";
    }
    return "unknown";
}

FailureCause strengthFailureCause(bool shearLimit, double radius, double initialRadius) {
    if (shearLimit) return FailureCause::Shear;
    return radius < initialRadius ? FailureCause::StressCorrosion : FailureCause::Tension;
}

}  // namespace agedem::engine
