#pragma once
/// Bond failures are data: every failure appends one record to the simulation's event log.

#include <agedem/engine/Types.hpp>

#include <cstddef>
#include <string_view>

namespace agedem::engine {

/// Why a bond broke (docs/physics.md, "Failure causes"; the paper's Fig. 12 separates
/// fractures owed to stress corrosion from breakage at the shear strength).
enum class FailureCause : std::uint8_t {
    Tension,          ///< sigma >= sigma_c in a bond never corroded (loading, redistribution)
    Shear,            ///< tau >= tau_c, corroded or not (the shear strength was reached)
    StressCorrosion,  ///< sigma >= sigma_c in a bond whose section corrosion has reduced
    Implosion,        ///< corrosion shrank Rb below the implosion fraction of its initial value
};
/// Number of FailureCause values (for tables indexed by cause).
inline constexpr std::size_t kFailureCauseCount = 4;
std::string_view toString(FailureCause c);

/// The one rule both clocks and the engine use for a bond that reached a strength limit
/// (docs/physics.md, "Failure causes"): Shear when the limit reached is the shear strength;
/// otherwise StressCorrosion when the bond's radius is below its radius at bonding (m), and
/// Tension when it is not. The same failure therefore gets the same label in every clock.
FailureCause strengthFailureCause(bool shearLimit, double radius, double initialRadius);

struct BondFailure {
    BondId bond = -1;
    ParticleId particle1 = -1, particle2 = -1;
    double time = 0.0;  ///< physical time of the failure, s
    FailureCause cause = FailureCause::Tension;
    double sigma = 0.0;            ///< peak normal stress at failure, Pa (tension-positive)
    double tau = 0.0;              ///< peak shear stress at failure, Pa
    double radius = 0.0;           ///< bond radius at failure, m
    double initialRadius = 0.0;    ///< bond radius at bonding, m (radius / initialRadius < 1:
                                   ///< corroded)
    Vec3 position = Vec3::Zero();  ///< bond centre, m
};

}  // namespace agedem::engine
