/// Leapfrog (velocity Verlet) with Cundall local damping per degree of freedom,
/// F_d = -alpha |F| sign(v) (PFC manual, "local damping"; docs/physics.md "damping and density
/// scaling"), or undamped after a FIRE velocity update (Bitzek et al. 2006; docs/physics.md
/// "Damping"). Walls move kinematically with their velocities.

#include "Effects.hpp"

#include <cmath>

namespace agedem::engine::detail {

namespace {

// FIRE constants (Bitzek et al. 2006, their recommended values). The step itself is not
// adapted: density scaling already sets dt at the stability limit of every particle.
constexpr double kFireMixingDecay = 0.99;
constexpr long kFireDelaySteps = 5;

/// The FIRE velocity update from the current forces: while the motion goes downhill (power
/// F . v > 0) the velocity is turned towards the acceleration, v <- (1 - a) v + a |v| a_hat,
/// separately for translations and rotations (their norms have different units), and the
/// mixing a decays after a few downhill steps; going uphill stops every particle. Serial sums
/// in particle order: the result does not depend on the thread count.
void fireUpdate(State& st, ParticleStore& ps) {
    const std::size_t n = ps.size();
    auto& vel = ps.velocity();
    auto& omg = ps.angularVelocity();
    const auto& force = ps.force();
    const auto& torque = ps.torque();
    double power = 0.0, vv = 0.0, ww = 0.0, aa = 0.0, bb = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
        if (st.invMass[p] == 0.0) continue;
        power += force[p].dot(vel[p]) + torque[p].dot(omg[p]);
        vv += vel[p].squaredNorm();
        ww += omg[p].squaredNorm();
        aa += (force[p] * st.invMass[p]).squaredNorm();
        bb += (torque[p] * st.invInertia[p]).squaredNorm();
    }
    State::Fire& f = st.fire;
    if (power > 0.0) {
        const double a = f.mixing;
        const double cv = aa > 0.0 ? std::sqrt(vv / aa) : 0.0;
        const double cw = bb > 0.0 ? std::sqrt(ww / bb) : 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            if (st.invMass[p] == 0.0) continue;
            vel[p] = (1.0 - a) * vel[p] + (a * cv * st.invMass[p]) * force[p];
            omg[p] = (1.0 - a) * omg[p] + (a * cw * st.invInertia[p]) * torque[p];
        }
        if (++f.downhillSteps > kFireDelaySteps) f.mixing *= kFireMixingDecay;
    } else {
        for (std::size_t p = 0; p < n; ++p) {
            if (st.invMass[p] == 0.0) continue;
            vel[p].setZero();
            omg[p].setZero();
        }
        f = State::Fire{};
    }
}

}  // namespace

void resetFire(State& st) {
    st.fire = State::Fire{};
}

void leapfrog(State& st, ParticleStore& ps, const IntegratorSettings& is) {
    double alpha = is.localDamping;
    if (is.damping == Damping::Fire) {
        fireUpdate(st, ps);
        alpha = 0.0;
    }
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
