#pragma once
/// Rigid planar walls (platens).

#include <agedem/engine/Types.hpp>

namespace agedem::engine {

/// An infinite rigid plane. Particles live on the side the normal points to; a particle of
/// radius R at x overlaps the wall by R - (x - point).normal when that is positive.
struct Wall {
    Vec3 point = Vec3::Zero();     ///< a point of the plane, m
    Vec3 normal = Vec3::UnitZ();   ///< unit normal pointing into the particles
    Vec3 velocity = Vec3::Zero();  ///< m/s (per relaxation step when density scaling is on)
};

/// Linear frictional contact (PFC5 `linear`): kn = A E / L with A = pi min(R1,R2)^2 and
/// L = R1 + R2 (ball-ball) or A = pi R^2, L = R (ball-wall); ks = kn / kratio; no tension;
/// Coulomb slip |Fs| <= mu Fn.
struct ContactMaterial {
    double youngsModulus = 70e9;  ///< effective modulus E, Pa (> 0)
    double stiffnessRatio = 2.5;  ///< kn / ks (> 0)
    double friction = 0.5;        ///< mu (>= 0)
};

/// How the servo moves its platen.
enum class ServoMode : std::uint8_t {
    /// PFC wall servo: v = G (F_target - F_wall), G = gainFactor / (K_c dt), K_c the summed
    /// normal stiffness of the contacts on the wall (re-evaluated every cycle), |v| <= maxSpeed.
    /// Robust, but it lags when the assembly is much softer than its wall contacts.
    Pfc,
    /// Force-driven platen: the wall is one more damped degree of freedom of the relaxation,
    /// pushed by F_target against the contact reaction, with a density-scaled mass
    /// (massSafety K_c dt^2) and the same local damping as the particles; |v| <= maxSpeed.
    /// At equilibrium F_wall = F_target exactly; it converges with the assembly, not after it.
    Dynamic,
};

/// Platen servo holding a target force on one wall.
struct ServoSettings {
    ServoMode mode = ServoMode::Dynamic;
    std::size_t wall = 0;      ///< index of the servo-controlled wall
    double targetForce = 1.0;  ///< compressive force to hold, N (> 0)
    double gainFactor = 0.5;   ///< alpha_s (PFC default 0.8), dimensionless, in (0, 1]
    double maxSpeed = 1e-9;    ///< m per relaxation step (> 0)
    double tolerance = 1e-3;   ///< relative force error accepted at equilibrium (> 0)
};

/// A uniform normal traction on the side of a z-cylinder (docs/physics.md, "Lateral pressure"):
/// the paper's lateral boundary condition sigma_tt on the nominal-contact disk. The side is
/// divided into cells about one mean particle diameter square; in each cell the outermost
/// particle carries the cell's share `pressure x cell area`, pushed towards the axis through its
/// current position (a follower load). Carriers are chosen at set-up.
struct LateralPressure {
    Vec3 axisPoint = Vec3::Zero();  ///< a point of the cylinder axis (the axis is along z), m
    double radius = 0.0;            ///< side radius R, m (> 0)
    /// Pa, compression-positive: > 0 pushes the side towards the axis (paper Table 5 sign).
    double pressure = 0.0;
    /// Only particles whose outer edge reaches within this distance of the side carry load, m
    /// (0 = two mean particle diameters).
    double shellDepth = 0.0;
};

}  // namespace agedem::engine
