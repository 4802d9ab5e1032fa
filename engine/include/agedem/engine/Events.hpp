#pragma once
/// Bond failures are data: every failure appends one record to the simulation's event log.

#include <agedem/engine/Types.hpp>

#include <string_view>

namespace agedem::engine {

/// Why a bond broke.
enum class FailureCause : std::uint8_t {
    Tension,          ///< sigma >= sigma_c reached mechanically (load redistribution, loading)
    Shear,            ///< tau >= tau_c reached mechanically
    StressCorrosion,  ///< the bond's own corrosion brought sigma or tau to its strength
    Implosion,        ///< corrosion shrank Rb below the implosion fraction of its initial value
};
std::string_view toString(FailureCause c);

struct BondFailure {
    BondId bond = -1;
    ParticleId particle1 = -1, particle2 = -1;
    double time = 0.0;  ///< physical time of the failure, s
    FailureCause cause = FailureCause::Tension;
    double sigma = 0.0;            ///< peak normal stress at failure, Pa (tension-positive)
    double tau = 0.0;              ///< peak shear stress at failure, Pa
    double radius = 0.0;           ///< bond radius at failure, m
    Vec3 position = Vec3::Zero();  ///< bond centre, m
};

}  // namespace agedem::engine
