/// Simulation::saveState / loadState: the whole state clone() copies, as a versioned binary
/// record (docs/checkpoints.md, "Simulation state"). Every field of detail::State is written,
/// derived ones (neighbour lists, incidence lists, scaled inertias, the last force evaluation)
/// included: rebuilding them would reorder nothing but could change the cycle at which the next
/// neighbour rebuild happens, and a resumed run must continue bit for bit.
///
/// A new field of State, ParticleStore or BondStore needs one line in each of write() and
/// read() below and a version bump.

#include "Effects.hpp"
#include "SimulationState.hpp"

#include <agedem/engine/BinaryIo.hpp>
#include <agedem/engine/Simulation.hpp>

#include <istream>
#include <ostream>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace agedem::engine {

namespace detail {

namespace {

constexpr std::uint64_t kMagic = 0x5453444d45474141ull;  // "AAGEMDST" read little-endian
constexpr std::uint64_t kVersion = 5;
// Version 3 lacks the reach and its fragments (State::reach): read with the reach left to be
// found again at the next update, as the engines that wrote it did on resuming it
// (docs/checkpoints.md, "Simulation state").
constexpr std::uint64_t kOldestReadable = 3;
constexpr std::uint64_t kEndTag = 0x444e45ull;  // "END"

void writeMaterial(BinaryWriter& w, const ContactMaterial& m) {
    w.f64(m.youngsModulus);
    w.f64(m.stiffnessRatio);
    w.f64(m.friction);
}
ContactMaterial readMaterial(BinaryReader& r) {
    ContactMaterial m;
    m.youngsModulus = r.f64();
    m.stiffnessRatio = r.f64();
    m.friction = r.f64();
    return m;
}

void writeIncidence(BinaryWriter& w, const Incidence& inc) {
    w.vector(inc.start);
    w.vector(inc.entries);
}
Incidence readIncidence(BinaryReader& r) {
    Incidence inc;
    inc.start = r.vector<std::uint32_t>();
    inc.entries = r.vector<std::uint32_t>();
    for (const std::uint32_t code : inc.entries)
        if (code >= inc.entries.size())
            throw ParameterError("checkpoint: malformed incidence list");
    inc.indexSlots();
    return inc;
}

// The file keeps every interaction's force on j and torques on i and on j, as before the
// engine kept its loads in incidence order (IncidentLoad): the format is unchanged. One field
// of one side of every interaction (none before a set-up stored any).
std::vector<Vec3> perInteraction(const Incidence& inc, const std::vector<IncidentLoad>& loads,
                                 bool onJ, Vec3 IncidentLoad::*field) {
    const std::size_t items = loads.empty() ? 0 : inc.slot.size() / 2;
    std::vector<Vec3> out(items);
    for (std::size_t k = 0; k < items; ++k) out[k] = loads[inc.slot[2 * k + (onJ ? 1 : 0)]].*field;
    return out;
}

void writeLoads(BinaryWriter& w, const Incidence& inc, const std::vector<IncidentLoad>& loads) {
    w.vector(perInteraction(inc, loads, true, &IncidentLoad::force));
    w.vector(perInteraction(inc, loads, false, &IncidentLoad::torque));
    w.vector(perInteraction(inc, loads, true, &IncidentLoad::torque));
}

std::vector<IncidentLoad> loadsInIncidenceOrder(const Incidence& inc,
                                                const std::vector<Vec3>& forceJ,
                                                const std::vector<Vec3>& torqueI,
                                                const std::vector<Vec3>& torqueJ) {
    if (torqueI.size() != forceJ.size() || torqueJ.size() != forceJ.size() ||
        inc.slot.size() != 2 * forceJ.size())
        throw ParameterError("checkpoint: malformed interaction loads");
    std::vector<IncidentLoad> loads(inc.entries.size());
    for (std::size_t k = 0; k < forceJ.size(); ++k)
        storeIncidentLoads(inc, loads, k, forceJ[k], torqueI[k], torqueJ[k]);
    return loads;
}

}  // namespace

struct StateIo {
    static void write(const Simulation& sim, BinaryWriter& w) {
        w.u64(kMagic);
        w.u64(kVersion);

        const IntegratorSettings& is = sim.m_integrator;
        w.f64(is.dt);
        w.boolean(is.densityScaling);
        w.f64(is.localDamping);
        w.u64(static_cast<std::uint64_t>(is.damping));
        w.f64(sim.m_state->fire.mixing);
        w.i64(sim.m_state->fire.downhillSteps);
        w.f64(is.massSafety);
        w.f64(is.skinFraction);
        w.i64(is.threads);
        w.f64(sim.m_time);
        w.u64(sim.m_bondEvaluations);
        w.u64(sim.m_cycles);

        const ParticleStore& ps = sim.m_particles;
        w.vector(ps.m_id);
        w.vector(ps.m_position);
        w.vector(ps.m_velocity);
        w.vector(ps.m_angularVelocity);
        w.vector(ps.m_force);
        w.vector(ps.m_torque);
        w.vector(ps.m_radius);
        w.vector(ps.m_mass);
        w.vector(ps.m_inertia);
        w.vector(ps.m_fixed);
        w.i64(ps.m_nextId);

        w.boolean(sim.m_bonds != nullptr);
        if (sim.m_bonds) {
            const BondStore& bs = *sim.m_bonds;
            w.vector(bs.id);
            w.vector(bs.i);
            w.vector(bs.j);
            w.vector(bs.radius);
            w.vector(bs.radius0);
            w.vector(bs.knBar);
            w.vector(bs.ksBar);
            w.vector(bs.sigmaC);
            w.vector(bs.tauC);
            w.vector(bs.restLength);
            w.vector(bs.shear);
            w.vector(bs.twist);
            w.vector(bs.bend);
            w.vector(bs.state);
            w.u64(bs.m_activeCount);
            w.i64(bs.m_nextId);
        }

        w.u64(sim.m_failures.size());
        for (const BondFailure& f : sim.m_failures) {
            w.i64(f.bond);
            w.i64(f.particle1);
            w.i64(f.particle2);
            w.f64(f.time);
            w.item(f.cause);
            w.f64(f.sigma);
            w.f64(f.tau);
            w.f64(f.radius);
            w.f64(f.initialRadius);
            w.vec3(f.position);
        }

        const State& st = *sim.m_state;
        w.boolean(st.setUp);
        w.f64(st.dt);
        w.vector(st.activeBonds);
        w.boolean(st.activeBondsDirty);
        writeLoads(w, st.bondIncidence, st.bondLoads);
        w.boolean(st.deferFailures);
        w.u64(st.pendingFailures);
        w.vector(st.bondFail);
        writeIncidence(w, st.bondIncidence);
        w.u64(st.bondIncidenceSize);

        w.boolean(st.contactMaterial.has_value());
        if (st.contactMaterial) writeMaterial(w, *st.contactMaterial);
        w.vector(st.pairI);
        w.vector(st.pairJ);
        w.vector(st.pairShear);
        writeLoads(w, st.pairIncidence, st.pairLoads);
        w.vector(st.pairNormal);
        writeIncidence(w, st.pairIncidence);
        w.vector(st.refPosition);
        w.f64(st.skin);
        w.vec3(st.reach.lo);
        w.vec3(st.reach.hi);
        w.vector(st.reach.fragmentStart);
        w.vector(st.reach.fragmentMembers);
        w.boolean(st.reach.dirty);

        w.u64(st.walls.size());
        for (const State::WallData& wd : st.walls) {
            w.vec3(wd.wall.point);
            w.vec3(wd.wall.normal);
            w.vec3(wd.wall.velocity);
            writeMaterial(w, wd.material);
            w.vec3(wd.refPoint);
            w.vector(wd.shear);
            w.vector(wd.normalForce);
            w.f64(wd.force);
            w.f64(wd.stiffness);
            w.f64(wd.reachStiffness);
        }

        w.boolean(st.servo.has_value());
        if (st.servo) {
            const ServoSettings& s = *st.servo;
            w.item(s.mode);
            w.u64(s.wall);
            w.f64(s.targetForce);
            w.f64(s.gainFactor);
            w.f64(s.maxSpeed);
            w.f64(s.tolerance);
        }
        w.vec3(st.gravity);
        w.boolean(st.hasGravity);
        w.u64(st.loads.size());
        for (const State::AppliedLoad& l : st.loads) {
            w.u64(l.p);
            w.vec3(l.force);
            w.vec3(l.torque);
        }
        w.boolean(st.lateral.has_value());
        if (st.lateral) {
            w.vec3(st.lateral->axisPoint);
            w.f64(st.lateral->radius);
            w.f64(st.lateral->pressure);
            w.f64(st.lateral->shellDepth);
            w.vector(st.lateralCarrier);
            w.vector(st.lateralCarrierMagnitude);
            w.f64(st.lateralArea);
        }

        w.vector(st.invMass);
        w.vector(st.invInertia);
        w.vector(st.unbalanced);
        w.boolean(st.forcesCurrent);
        w.u64(kEndTag);
        if (!w.good())
            throw ParameterError("checkpoint: the simulation state could not be written");
    }

    static Simulation read(BinaryReader& r) {
        if (r.u64() != kMagic) throw ParameterError("checkpoint: not an agedem simulation state");
        const std::uint64_t version = r.u64();
        if (version < kOldestReadable || version > kVersion)
            throw ParameterError("checkpoint: simulation state version " + std::to_string(version) +
                                 " (this agedem reads versions " + std::to_string(kOldestReadable) +
                                 " to " + std::to_string(kVersion) + ")");
        Simulation sim;
        IntegratorSettings& is = sim.m_integrator;
        is.dt = r.f64();
        is.densityScaling = r.boolean();
        is.localDamping = r.f64();
        const std::uint64_t damping = r.u64();
        if (damping > static_cast<std::uint64_t>(Damping::AdaptiveViscous))
            throw ParameterError("checkpoint: unknown damping " + std::to_string(damping));
        is.damping = static_cast<Damping>(damping);
        const double fireMixing = r.f64();
        const long fireDownhill = static_cast<long>(r.i64());
        is.massSafety = r.f64();
        is.skinFraction = r.f64();
        is.threads = static_cast<int>(r.i64());
        sim.m_time = r.f64();
        sim.m_bondEvaluations = r.u64();
        sim.m_cycles = r.u64();

        ParticleStore& ps = sim.m_particles;
        ps.m_id = r.vector<ParticleId>();
        ps.m_position = r.vector<Vec3>();
        ps.m_velocity = r.vector<Vec3>();
        ps.m_angularVelocity = r.vector<Vec3>();
        ps.m_force = r.vector<Vec3>();
        ps.m_torque = r.vector<Vec3>();
        ps.m_radius = r.vector<double>();
        ps.m_mass = r.vector<double>();
        ps.m_inertia = r.vector<double>();
        ps.m_fixed = r.vector<std::uint8_t>();
        ps.m_nextId = r.i64();
        const std::size_t n = ps.m_id.size();
        for (const std::size_t size :
             {ps.m_position.size(), ps.m_velocity.size(), ps.m_angularVelocity.size(),
              ps.m_force.size(), ps.m_torque.size(), ps.m_radius.size(), ps.m_mass.size(),
              ps.m_inertia.size(), ps.m_fixed.size()})
            if (size != n) throw ParameterError("checkpoint: malformed particle arrays");

        if (r.boolean()) {
            sim.m_bonds = std::make_unique<BondStore>();
            BondStore& bs = *sim.m_bonds;
            bs.id = r.vector<BondId>();
            bs.i = r.vector<ParticleIndex>();
            bs.j = r.vector<ParticleIndex>();
            bs.radius = r.vector<double>();
            bs.radius0 = r.vector<double>();
            bs.knBar = r.vector<double>();
            bs.ksBar = r.vector<double>();
            bs.sigmaC = r.vector<double>();
            bs.tauC = r.vector<double>();
            bs.restLength = r.vector<double>();
            bs.shear = r.vector<Vec3>();
            bs.twist = r.vector<double>();
            bs.bend = r.vector<Vec3>();
            // Up to version 4 the state kept each bond's axis at its last update, which nothing
            // reads (the frame is taken from the positions at every evaluation).
            if (version < 5) r.vector<Vec3>();
            bs.state = r.vector<BondState>();
            bs.m_activeCount = r.u64();
            bs.m_nextId = r.i64();
            const std::size_t nb = bs.id.size();
            for (const std::size_t size :
                 {bs.i.size(), bs.j.size(), bs.radius.size(), bs.radius0.size(), bs.knBar.size(),
                  bs.ksBar.size(), bs.sigmaC.size(), bs.tauC.size(), bs.restLength.size(),
                  bs.shear.size(), bs.twist.size(), bs.bend.size(), bs.state.size()})
                if (size != nb) throw ParameterError("checkpoint: malformed bond arrays");
            for (std::size_t b = 0; b < nb; ++b)
                if (bs.i[b] >= n || bs.j[b] >= n)
                    throw ParameterError("checkpoint: malformed bond arrays");
        }

        const std::uint64_t nf = r.u64();
        for (std::uint64_t k = 0; k < nf; ++k) {
            BondFailure f;
            f.bond = r.i64();
            f.particle1 = r.i64();
            f.particle2 = r.i64();
            f.time = r.f64();
            f.cause = r.item<FailureCause>();
            f.sigma = r.f64();
            f.tau = r.f64();
            f.radius = r.f64();
            f.initialRadius = r.f64();
            f.position = r.vec3();
            sim.m_failures.push_back(f);
        }

        State& st = *sim.m_state;
        st.fire.mixing = fireMixing;
        st.fire.downhillSteps = fireDownhill;
        st.setUp = r.boolean();
        st.dt = r.f64();
        st.activeBonds = r.vector<BondIndex>();
        st.activeBondsDirty = r.boolean();
        const auto bondForceJ = r.vector<Vec3>();
        const auto bondTorqueI = r.vector<Vec3>();
        const auto bondTorqueJ = r.vector<Vec3>();
        st.deferFailures = r.boolean();
        st.pendingFailures = r.u64();
        st.bondFail = r.vector<std::uint8_t>();
        st.bondIncidence = readIncidence(r);
        st.bondLoads =
            loadsInIncidenceOrder(st.bondIncidence, bondForceJ, bondTorqueI, bondTorqueJ);
        st.bondIncidenceSize = r.u64();

        if (r.boolean()) st.contactMaterial = readMaterial(r);
        st.pairI = r.vector<ParticleIndex>();
        st.pairJ = r.vector<ParticleIndex>();
        st.pairShear = r.vector<Vec3>();
        const auto pairForceJ = r.vector<Vec3>();
        const auto pairTorqueI = r.vector<Vec3>();
        const auto pairTorqueJ = r.vector<Vec3>();
        st.pairNormal = r.vector<double>();
        st.pairIncidence = readIncidence(r);
        st.pairLoads =
            loadsInIncidenceOrder(st.pairIncidence, pairForceJ, pairTorqueI, pairTorqueJ);
        st.refPosition = r.vector<Vec3>();
        st.skin = r.f64();
        if (version >= 4) {
            st.reach.lo = r.vec3();
            st.reach.hi = r.vec3();
            st.reach.fragmentStart = r.vector<std::uint32_t>();
            st.reach.fragmentMembers = r.vector<ParticleIndex>();
            st.reach.dirty = r.boolean();
        }
        if (!st.reach.fragmentStart.empty() &&
            (st.reach.fragmentStart.front() != 0 ||
             st.reach.fragmentStart.back() != st.reach.fragmentMembers.size()))
            throw ParameterError("checkpoint: malformed fragment lists");
        for (const ParticleIndex p : st.reach.fragmentMembers)
            if (p >= ps.size()) throw ParameterError("checkpoint: malformed fragment lists");

        const std::uint64_t nw = r.u64();
        for (std::uint64_t k = 0; k < nw; ++k) {
            State::WallData wd;
            wd.wall.point = r.vec3();
            wd.wall.normal = r.vec3();
            wd.wall.velocity = r.vec3();
            wd.material = readMaterial(r);
            wd.refPoint = r.vec3();
            wd.shear = r.vector<Vec3>();
            wd.normalForce = r.vector<double>();
            wd.force = r.f64();
            wd.stiffness = r.f64();
            wd.reachStiffness = r.f64();
            // The candidate list is not stored: it follows from the last build's positions.
            wd.refNormal = wd.wall.normal;
            if (st.setUp) {
                if (wd.shear.size() != ps.size() || wd.normalForce.size() != ps.size() ||
                    st.refPosition.size() != ps.size())
                    throw ParameterError("checkpoint: malformed wall arrays");
                rebuildWallCandidates(wd, st.refPosition, ps.radius(), st.skin);
            }
            st.walls.push_back(std::move(wd));
        }

        if (r.boolean()) {
            ServoSettings s;
            s.mode = r.item<ServoMode>();
            s.wall = r.u64();
            s.targetForce = r.f64();
            s.gainFactor = r.f64();
            s.maxSpeed = r.f64();
            s.tolerance = r.f64();
            if (s.wall >= st.walls.size()) throw ParameterError("checkpoint: malformed servo");
            st.servo = s;
        }
        st.gravity = r.vec3();
        st.hasGravity = r.boolean();
        const std::uint64_t nl = r.u64();
        for (std::uint64_t k = 0; k < nl; ++k) {
            State::AppliedLoad l;
            l.p = static_cast<ParticleIndex>(r.u64());
            l.force = r.vec3();
            l.torque = r.vec3();
            st.loads.push_back(l);
        }
        if (r.boolean()) {
            LateralPressure lp;
            lp.axisPoint = r.vec3();
            lp.radius = r.f64();
            lp.pressure = r.f64();
            lp.shellDepth = r.f64();
            st.lateral = lp;
            st.lateralCarrier = r.vector<ParticleIndex>();
            st.lateralCarrierMagnitude = r.vector<double>();
            st.lateralArea = r.f64();
            if (st.lateralCarrier.size() != st.lateralCarrierMagnitude.size())
                throw ParameterError("checkpoint: malformed lateral pressure");
        }

        st.invMass = r.vector<double>();
        st.invInertia = r.vector<double>();
        st.unbalanced = r.vector<double>();
        st.forcesCurrent = r.boolean();
        r.expect(kEndTag, "simulation state (end marker)");

        // The worker count is the machine's, not the saved one: results do not depend on it
        // (ARCHITECTURE.md, "Execution model"), and setup() would choose it the same way.
#ifdef _OPENMP
        st.threads = is.threads > 0 ? is.threads : omp_get_max_threads();
#else
        st.threads = 1;
#endif
        return sim;
    }
};

}  // namespace detail

void Simulation::saveState(std::ostream& os) const {
    BinaryWriter w(os);
    detail::StateIo::write(*this, w);
}

Simulation Simulation::loadState(std::istream& is) {
    BinaryReader r(is);
    return detail::StateIo::read(r);
}

}  // namespace agedem::engine
