/// Leapfrog (velocity Verlet) with Cundall local damping per degree of freedom,
/// F_d = -alpha |F| sign(v) (PFC manual, "local damping"; docs/physics.md "damping and density
/// scaling"), or undamped after a FIRE velocity update (Bitzek et al. 2006; docs/physics.md
/// "Damping"). Under local damping a loose particle out of the model's reach stops, and a
/// bonded fragment out of it loses its drift. Walls move kinematically with their velocities.

#include "Effects.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace agedem::engine::detail {

namespace {

bool outsideModelReach(const State& st, const Vec3& x) {
    return st.reach.lo.x() <= st.reach.hi.x() &&
           ((x.array() < st.reach.lo.array()).any() || (x.array() > st.reach.hi.array()).any());
}

std::span<const ParticleIndex> membersOfFragment(const State& st, std::size_t f) {
    const auto& r = st.reach;
    return {r.fragmentMembers.data() + r.fragmentStart[f],
            r.fragmentStart[f + 1] - r.fragmentStart[f]};
}

/// The fragments (State::reach) that lie wholly outside the model's reach with no net load on
/// them: their bonds pull their members together, but nothing moves them as a whole.
std::vector<std::size_t> fragmentsAdrift(const State& st, const ParticleStore& ps) {
    std::vector<std::size_t> out;
    const std::size_t fragments =
        st.reach.fragmentStart.empty() ? 0 : st.reach.fragmentStart.size() - 1;
    const auto& pos = ps.position();
    for (std::size_t f = 0; f < fragments; ++f) {
        const auto m = membersOfFragment(st, f);
        const bool outside = std::all_of(
            m.begin(), m.end(), [&](ParticleIndex p) { return outsideModelReach(st, pos[p]); });
        if (outside && carriesNoNetLoad(ps, m)) out.push_back(f);
    }
    return out;
}

/// Takes the drift out of a fragment's step: its members' mean velocity (by scaled mass) and
/// the move it made. What stays is their motion relative to each other, which the bonds and the
/// damping bring to rest, so the fragment settles where it is instead of coasting away.
void stopDrift(const State& st, ParticleStore& ps, std::size_t f) {
    const auto m = membersOfFragment(st, f);
    auto& pos = ps.position();
    auto& vel = ps.velocity();
    Vec3 momentum = Vec3::Zero();
    double mass = 0.0;
    for (const ParticleIndex p : m) {
        momentum += vel[p] / st.invMass[p];
        mass += 1.0 / st.invMass[p];
    }
    const Vec3 drift = momentum / mass;
    for (const ParticleIndex p : m) {
        vel[p] -= drift;
        pos[p] -= drift * st.dt;
    }
}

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

void resetDampingState(State& st) {
    st.fire = State::Fire{};
    st.viscous = State::Viscous{};
}

namespace {

/// The damping rate of adaptive dynamic relaxation: c = 2 omega, omega^2 the Rayleigh quotient
/// -(dx . dF) / (dx . M dx) of the last step (dx = v dt, the move between the two force
/// evaluations; rotations with their inertia). Kept from the step before when the quotient is
/// not positive (a sliding contact, a step with no motion), capped at the stability limit
/// c dt < 2. Serial sums in particle order: independent of the thread count.
void updateViscousRate(State& st, const ParticleStore& ps) {
    State::Viscous& v = st.viscous;
    const std::size_t n = ps.size();
    const auto& force = ps.force();
    const auto& torque = ps.torque();
    if (v.force.size() == n) {
        const auto& vel = ps.velocity();
        const auto& omg = ps.angularVelocity();
        double work = 0.0, inertia = 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            if (st.invMass[p] == 0.0) continue;
            work -= vel[p].dot(force[p] - v.force[p]) + omg[p].dot(torque[p] - v.torque[p]);
            inertia +=
                vel[p].squaredNorm() / st.invMass[p] + omg[p].squaredNorm() / st.invInertia[p];
        }
        // work and inertia carry dt and dt^2 less than dx . dF and dx . M dx: omega^2 = work /
        // (inertia dt).
        if (work > 0.0 && inertia > 0.0) v.rate = 2.0 * std::sqrt(work / (inertia * st.dt));
        v.rate = std::min(v.rate, 1.9 / st.dt);
    }
    v.force = force;
    v.torque = torque;
}

}  // namespace

void leapfrog(State& st, ParticleStore& ps, const IntegratorSettings& is) {
    double alpha = is.localDamping;
    if (is.damping == Damping::Fire) {
        fireUpdate(st, ps);
        alpha = 0.0;
    }
    // Adaptive viscous: v <- ((1 - c dt / 2) v + dt F / m) / (1 + c dt / 2), the central
    // difference of m dv/dt = F - c m v; local damping until a first rate is known.
    double keep = 1.0, gain = 1.0;
    if (is.damping == Damping::AdaptiveViscous) {
        updateViscousRate(st, ps);
        if (st.viscous.rate > 0.0) {
            const double h = 0.5 * st.viscous.rate * st.dt;
            keep = (1.0 - h) / (1.0 + h);
            gain = 1.0 / (1.0 + h);
            alpha = 0.0;
        }
    }
    const std::size_t n = ps.size();
    const double dt = st.dt;
    // Free fragments wholly out of reach, from the positions before the move (the same test as
    // a single particle's below, for a bonded cluster).
    std::vector<std::size_t> drifting;
    if (alpha > 0.0) drifting = fragmentsAdrift(st, ps);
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
        if (alpha > 0.0 && f.isZero(0.0) && t.isZero(0.0) && outsideModelReach(st, pos[p])) {
            // Local damping takes a fraction of the force's work, so a fragment with nothing on
            // it keeps its speed: once out of reach of the model it would coast away for the
            // rest of the run, rebuilding the neighbour lists every few cycles and stretching
            // the search grid after it. Out there nothing can touch it again, so it stops
            // (docs/physics.md, "Damping and density scaling").
            vel[p].setZero();
            omg[p].setZero();
            continue;
        }
        if (alpha > 0.0) {
            for (int d = 0; d < 3; ++d) {
                if (vel[p][d] != 0.0)
                    f[d] -= alpha * std::abs(f[d]) * std::copysign(1.0, vel[p][d]);
                if (omg[p][d] != 0.0)
                    t[d] -= alpha * std::abs(t[d]) * std::copysign(1.0, omg[p][d]);
            }
        }
        vel[p] = keep * vel[p] + f * (gain * st.invMass[p] * dt);
        omg[p] = keep * omg[p] + t * (gain * st.invInertia[p] * dt);
        pos[p] += vel[p] * dt;
    }
    for (const std::size_t f : drifting) stopDrift(st, ps, f);
    for (auto& wd : st.walls) wd.wall.point += wd.wall.velocity * dt;
}

}  // namespace agedem::engine::detail
