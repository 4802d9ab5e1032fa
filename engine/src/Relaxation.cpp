/// Quasi-static relaxation: cycles until the unbalanced-force ratio (and the servo force) is
/// met, and the aggregate diagnostics it is judged on.

#include "Effects.hpp"
#include "Log.hpp"
#include "QuasiStaticSolver.hpp"
#include "SimulationState.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace agedem::engine {

Eigen::Matrix3d Simulation::interactionStress(double volume) const {
    requirePositive("stress.volume", volume);
    const detail::State& st = *m_state;
    const auto& pos = m_particles.position();
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    // Love-Weber: the mean stress of a granular volume is the sum over its internal
    // interactions of force (x) branch vector over the volume (docs/physics.md, "Lateral
    // pressure"). Force on j and branch i -> j: a compressive pair gives a negative stress.
    if (m_bonds)
        for (const BondIndex b : st.activeBonds)
            sum += detail::forceOnJ(st.bondIncidence, st.bondLoads, b) *
                   (pos[m_bonds->j[b]] - pos[m_bonds->i[b]]).transpose();
    for (std::size_t k = 0; k < st.pairNormal.size(); ++k) {
        if (st.pairNormal[k] <= 0.0) continue;
        sum += detail::forceOnJ(st.pairIncidence, st.pairLoads, k) *
               (pos[st.pairJ[k]] - pos[st.pairI[k]]).transpose();
    }
    return -0.5 * (sum + sum.transpose()) / volume;
}

Diagnostics Simulation::diagnostics() const {
    Diagnostics d;
    const detail::State& st = *m_state;
    const std::size_t n = m_particles.size();
    std::size_t free = 0;
    for (std::size_t p = 0; p < n; ++p) {
        if (m_particles.fixed()[p]) continue;
        ++free;
        const double u = st.unbalanced.empty() ? 0.0 : st.unbalanced[p];
        d.meanUnbalancedForce += u;
        if (u > d.maxUnbalancedForce) {
            d.maxUnbalancedForce = u;
            d.worstParticle = p;
        }
        if (!st.invMass.empty() && st.invMass[p] > 0.0) {
            d.kineticEnergy += 0.5 * m_particles.velocity()[p].squaredNorm() / st.invMass[p];
            d.kineticEnergy +=
                0.5 * m_particles.angularVelocity()[p].squaredNorm() / st.invInertia[p];
        }
    }
    if (free) d.meanUnbalancedForce /= static_cast<double>(free);
    std::size_t count = 0;
    double sum = 0.0;
    if (m_bonds) {
        for (const BondIndex b : st.activeBonds) {
            const double f = detail::forceOnJ(st.bondIncidence, st.bondLoads, b).norm();
            sum += f;
            d.maxInteractionForce = std::max(d.maxInteractionForce, f);
            ++count;
        }
    }
    for (std::size_t k = 0; k < st.pairNormal.size(); ++k) {
        if (st.pairNormal[k] <= 0.0) continue;
        const double f = detail::forceOnJ(st.pairIncidence, st.pairLoads, k).norm();
        sum += f;
        d.maxInteractionForce = std::max(d.maxInteractionForce, f);
        ++count;
        ++d.touchingContacts;
    }
    for (const auto& wd : st.walls) {
        for (std::size_t p = 0; p < wd.normalForce.size(); ++p) {
            if (wd.normalForce[p] <= 0.0) continue;
            const double f = wd.normalForce[p];
            sum += f;
            d.maxInteractionForce = std::max(d.maxInteractionForce, f);
            ++count;
            ++d.touchingContacts;
        }
    }
    for (const auto& l : st.loads) {
        sum += l.force.norm() + l.torque.norm() / m_particles.radius()[l.p];
        ++count;
    }
    if (count) d.meanInteractionForce = sum / static_cast<double>(count);
    return d;
}

bool Simulation::unbalancedRatio(RatioKind kind, double& ratio) const {
    const Diagnostics d = diagnostics();
    const double num = kind == RatioKind::Mean ? d.meanUnbalancedForce : d.maxUnbalancedForce;
    if (!std::isfinite(num) || !std::isfinite(d.meanInteractionForce)) return false;
    ratio = d.meanInteractionForce > 0.0 ? num / d.meanInteractionForce : (num == 0.0 ? 0.0 : 1.0);
    return true;
}

RelaxResult Simulation::relax(const RelaxSettings& s) {
    requirePositive("relax.ratio", s.ratio);
    if (s.checkInterval <= 0) throw ParameterError("relax.checkInterval: must be > 0");
    if (s.maxCycles <= 0) throw ParameterError("relax.maxCycles: must be > 0");
    if (!m_state->setUp) setup();
    if (!m_state->forcesCurrent) computeForces();
    if (s.method == EquilibriumMethod::DampedRelaxation) return relaxDamped(s);
    auto& solver = m_state->implicit.solver;
    if (!solver) solver = std::make_unique<detail::QuasiStaticSolver>();
    const RelaxResult r = solver->solve(*this, s);
    if (r.converged || r.message.starts_with("numerical instability")) return r;
    // The implicit solve could not finish (a mechanism, a lost load path): damped relaxation
    // from where it stopped either finds the equilibrium or reports why not.
    detail::engineLog().debug("{}; continuing with damped relaxation", r.message);
    RelaxResult d = relaxDamped(s);
    d.iterations = r.iterations;
    d.factorizations = r.factorizations;
    d.failures += r.failures;
    d.message = r.message + "; damped relaxation: " + d.message;
    return d;
}

RelaxResult Simulation::relaxDamped(const RelaxSettings& s) {
    // Trace and the runaway message only: the active bonds of one particle (a scan of every
    // bond).
    auto bondsOf = [&](std::size_t p) {
        std::size_t c = 0;
        if (m_bonds)
            for (const BondIndex b : m_state->activeBonds)
                c += (m_bonds->i[b] == p || m_bonds->j[b] == p) ? 1 : 0;
        return c;
    };
    // The runaway message only: what acts on one particle (a scan of the pairs), so that a
    // user can tell a side load from a contact push or a wall.
    auto loadsOn = [&](std::size_t p) {
        const detail::State& st = *m_state;
        std::size_t touching = 0, walls = 0;
        for (std::size_t k = 0; k < st.pairI.size(); ++k)
            touching += (st.pairNormal[k] != 0.0 && (st.pairI[k] == p || st.pairJ[k] == p)) ? 1 : 0;
        for (const auto& wd : st.walls) walls += wd.normalForce[p] > 0.0 ? 1 : 0;
        bool carrier = false;
        for (std::size_t k = 0; k < st.lateralCarrier.size(); ++k)
            carrier =
                carrier || (st.lateralCarrier[k] == p && st.lateralCarrierMagnitude[k] != 0.0);
        std::ostringstream os;
        os << "force " << m_particles.force()[p].norm() << " N, touching " << touching
           << " particles and " << walls << " walls"
           << (carrier ? ", a lateral-pressure carrier" : "");
        return os.str();
    };
    RelaxResult r;
    const std::size_t failuresBefore = m_failures.size();
    const std::size_t rebuildsBefore = m_state->neighbourRebuilds;
    detail::resetDampingState(*m_state);
    // A quasi-static relaxation moves particles by far less than the model's size. A particle
    // that leaves the model's box by more than its size is driven by a load with nothing to
    // resist it (a loose particle under a side or applied load): no equilibrium exists, and
    // cycling on would only spend the cycle budget, each cycle slower as the search grid spans
    // the runaway, so the relaxation stops and says so.
    const auto& pos = m_particles.position();
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& x : pos) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
    }
    const double size = pos.empty() ? 0.0 : (hi - lo).maxCoeff();
    auto runaway = [&]() -> long {
        if (!(size > 0.0)) return -1;
        // Only a driven particle: a free one coasting with no force on it (a fragment left by
        // a failure) does not hold the equilibrium up.
        const auto& force = m_particles.force();
        for (std::size_t p = 0; p < pos.size(); ++p)
            if ((((lo - pos[p]).array() > size).any() || ((pos[p] - hi).array() > size).any()) &&
                force[p].squaredNorm() > 0.0)
                return static_cast<long>(p);
        return -1;
    };
    // Where the servo platen started: a model that collapses shows as a platen that travels
    // far during one relaxation (the runaway message reports it).
    const Vec3 platenStart =
        m_state->servo ? m_state->walls[m_state->servo->wall].wall.point : Vec3::Zero();
    long cycles = 0;
    for (;;) {
        double ratio = 0.0;
        if (!unbalancedRatio(s.kind, ratio)) {
            r.message = "numerical instability: non-finite forces after " + std::to_string(cycles) +
                        " cycles";
            r.cycles = cycles;
            break;
        }
        r.ratio = ratio;
        r.servoError = servoError();
        if (detail::engineLog().should_log(spdlog::level::trace)) {
            // Where the criterion is held up: the particle with the largest unbalanced force.
            const Diagnostics d = diagnostics();
            const std::size_t w = d.worstParticle;
            const Vec3& x = m_particles.position()[w];
            detail::engineLog().trace(
                "relax check at {} cycles: ratio {:.3g}, servo error {:.3g}, {} failures so far; "
                "worst particle {} "
                "(r {:.3g} m at {:.3g} {:.3g} {:.3g} m, speed {:.3g} m/cycle, spin {:.3g} "
                "rad/cycle, force {:.3g} N + torque / r {:.3g} N of {:.3g} N mean, scaled mass "
                "{:.3g}, {} bonds)",
                cycles, ratio, r.servoError, m_failures.size() - failuresBefore, w,
                m_particles.radius()[w], x.x(), x.y(), x.z(),
                m_particles.velocity()[w].norm() * m_state->dt,
                m_particles.angularVelocity()[w].norm() * m_state->dt,
                m_particles.force()[w].norm(),
                m_particles.torque()[w].norm() / m_particles.radius()[w], d.meanInteractionForce,
                m_state->invMass[w] > 0.0 ? 1.0 / m_state->invMass[w] : 0.0, bondsOf(w));
        }
        const bool servoOk = !m_state->servo || r.servoError <= m_state->servo->tolerance;
        if (cycles >= s.minCycles && ratio <= s.ratio && servoOk) {
            r.converged = true;
            r.cycles = cycles;
            r.message = "converged";
            break;
        }
        if (const long p = runaway(); p >= 0) {
            const Vec3& x = pos[static_cast<std::size_t>(p)];
            std::ostringstream os;
            os << "runaway: particle " << p << " left the model (at " << x.x() << " " << x.y()
               << " " << x.z() << " m, more than the model's size " << size
               << " m outside its box, " << bondsOf(static_cast<std::size_t>(p))
               << " active bonds, " << loadsOn(static_cast<std::size_t>(p)) << ") after " << cycles
               << " cycles";
            if (m_state->servo) {
                const auto& w = m_state->walls[m_state->servo->wall].wall;
                os << ", the servo platen having moved " << (w.point - platenStart).dot(w.normal)
                   << " m towards the model in them";
            }
            os << "; a load drives it with nothing to resist, so there is no equilibrium";
            r.message = os.str();
            r.cycles = cycles;
            break;
        }
        if (cycles >= s.maxCycles) {
            std::ostringstream os;
            os << "did not converge in " << cycles << " cycles: ratio " << ratio << " (target "
               << s.ratio << ")";
            if (m_state->servo) os << ", servo error " << r.servoError;
            os << "; the system may be failing";
            r.message = os.str();
            r.cycles = cycles;
            break;
        }
        for (long c = 0; c < s.checkInterval; ++c) cycle();
        cycles += s.checkInterval;
    }
    r.failures = m_failures.size() - failuresBefore;
    r.neighbourRebuilds = m_state->neighbourRebuilds - rebuildsBefore;
    detail::engineLog().debug(
        "relax {} after {} cycles (ratio {:.3g}, servo {:.3g}, {} failures, {} neighbour rebuilds)",
        r.converged ? "converged" : "FAILED", r.cycles, r.ratio, r.servoError, r.failures,
        r.neighbourRebuilds);
    return r;
}

}  // namespace agedem::engine
