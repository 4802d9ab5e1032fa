/// Leapfrog (velocity Verlet) with Cundall local damping per degree of freedom,
/// F_d = -alpha |F| sign(v) (PFC manual, "local damping"; docs/physics.md "damping and density
/// scaling"). Walls move kinematically with their velocities.

#include "Effects.hpp"

#include <cmath>

namespace agedem::engine::detail {

void leapfrog(State& st, ParticleStore& ps, double alpha) {
    const std::size_t n = ps.size();
    const double dt = st.dt;
    auto& pos = ps.position();
    auto& vel = ps.velocity();
    auto& omg = ps.angularVelocity();
    const auto& force = ps.force();
    const auto& torque = ps.torque();
    const int nt = st.threads;
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) {
        if (st.invMass[p] == 0.0) {  // fixed: moves kinematically with its prescribed velocity
            pos[p] += vel[p] * dt;
            continue;
        }
        Vec3 f = force[p], t = torque[p];
        if (alpha > 0.0) {
            for (int d = 0; d < 3; ++d) {
                if (vel[p][d] != 0.0)
                    f[d] -= alpha * std::abs(f[d]) * std::copysign(1.0, vel[p][d]);
                if (omg[p][d] != 0.0)
                    t[d] -= alpha * std::abs(t[d]) * std::copysign(1.0, omg[p][d]);
            }
        }
        vel[p] += f * (st.invMass[p] * dt);
        omg[p] += t * (st.invInertia[p] * dt);
        pos[p] += vel[p] * dt;
    }
    for (auto& wd : st.walls) wd.wall.point += wd.wall.velocity * dt;
}

}  // namespace agedem::engine::detail
