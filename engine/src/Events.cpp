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

}  // namespace agedem::engine
