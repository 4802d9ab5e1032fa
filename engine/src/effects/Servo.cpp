/// Servo platen holding a target force on one wall (docs/physics.md "servo").

#include "../Effects.hpp"

#include <algorithm>
#include <cmath>

namespace agedem::engine::detail {

void updateServo(State& st, const IntegratorSettings& is) {
    const ServoSettings& s = *st.servo;
    State::WallData& wd = st.walls[s.wall];
    const double dt = st.dt;
    double v = s.maxSpeed;
    if (s.mode == ServoMode::Pfc) {
        // PFC wall servo: v = G (F_target - F_wall), G = alpha_s / (K_c dt), |v| <= vmax.
        if (wd.stiffness > 0.0) {
            const double gain = s.gainFactor / (wd.stiffness * dt);
            v = std::clamp(gain * (s.targetForce - wd.force), -s.maxSpeed, s.maxSpeed);
        }
    } else if (wd.stiffness > 0.0) {
        // Damped platen dynamics: F = F_target - F_wall along the normal, local damping,
        // scaled mass from the summed stiffness that can touch the wall (refreshInertia).
        const double f = s.targetForce - wd.force;
        const double vOld = wd.wall.velocity.dot(wd.wall.normal);
        double fd = f;
        if (vOld != 0.0) fd -= is.localDamping * std::abs(f) * std::copysign(1.0, vOld);
        const double mass = is.massSafety * std::max(wd.stiffness, wd.reachStiffness) * dt * dt;
        v = std::clamp(vOld + fd / mass * dt, -s.maxSpeed, s.maxSpeed);
    }
    wd.wall.velocity = v * wd.wall.normal;
}

}  // namespace agedem::engine::detail
