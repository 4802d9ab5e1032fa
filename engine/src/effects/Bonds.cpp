/// Parallel bonds (Potyondy & Cundall 2004; PFC5 linearpbond), total formulation: forces are
/// the stiffness of the current radius times the stored deformation (docs/physics.md "bond
/// law"), so that a change of radius by corrosion needs no force update of its own.

#include "../Effects.hpp"

#include <agedem/engine/ParallelBond.hpp>

namespace agedem::engine::detail {

void refreshActiveBonds(State& st, const BondStore& bs) {
    if (!st.activeBondsDirty) return;
    st.activeBonds.clear();
    for (std::size_t b = 0; b < bs.size(); ++b)
        if (bs.isActive(static_cast<BondIndex>(b)))
            st.activeBonds.push_back(static_cast<BondIndex>(b));
    st.activeBondsDirty = false;
}

namespace {

enum class BondLoad { Carried, Failing };

/// One bond's forces and moments from its stored total deformation and current radius; a bond
/// at or over strength gets a cause in st.bondFail (and zero loads unless failures are deferred).
BondLoad evaluateBond(State& st, const BondStore& bs, BondIndex b, const BondFrame& fr) {
    const Vec3& nrm = fr.nrm;
    const double rb = bs.radius[b];
    const pbond::Section sec = pbond::section(rb);
    const double kn = bs.knBar[b], ks = bs.ksBar[b];
    const double un = fr.dist - bs.restLength[b];
    const Vec3& us = bs.shear[b];
    const double tw = bs.twist[b];
    const Vec3& bd = bs.bend[b];
    // Peak stresses at the bond rim (P&C 2004 eq. 11-12), the same closed form the
    // corrosion clocks use, so that a bond breaks here exactly when the clocks predict.
    const pbond::Stress s =
        pbond::stressFromDeformation({un, us.norm(), std::abs(tw), bd.norm()}, rb, kn, ks);
    BondLoad result = BondLoad::Carried;
    if (s.sigma >= bs.sigmaC[b] || s.tau >= bs.tauC[b]) {
        st.bondFail[b] = s.sigma >= bs.sigmaC[b] ? 1 : 2;
        result = BondLoad::Failing;
        if (!st.deferFailures) {
            clearIncidentLoads(st.bondIncidence, st.bondLoads, b);
            return result;
        }
    } else if (st.deferFailures) {
        st.bondFail[b] = 0;  // back below strength since the last evaluation
    }
    // Force on j: axial restoring force plus shear resisting j's displacement (the P&C
    // 2004 parallel-bond law in total form: Fn = kn A un, Fs = -ks A us).
    const Vec3 fj = -(kn * sec.area * un) * nrm - (ks * sec.area) * us;
    // Moments on j: twist about n and bending, resisting j's rotation relative to i
    // (Mt = -ks J theta_t, Mb = -kn I theta_b).
    const Vec3 mj = -(ks * sec.polar * tw) * nrm - (kn * sec.inertia) * bd;
    storeIncidentLoads(st.bondIncidence, st.bondLoads, b, fj, fr.armI.cross(-fj) - mj,
                       fr.armJ.cross(fj) + mj);
    return result;
}

/// Relative motion of the contact point (j relative to i) over dt, split into shear (in the
/// bond plane), twist (about n) and bending (in the plane), P&C 2004 incremental form; the
/// stored vectors are first rotated into the new bond plane.
void advanceBond(BondStore& bs, BondIndex b, const BondFrame& fr, const ParticleStore& ps,
                 double dt) {
    const auto& vel = ps.velocity();
    const auto& omg = ps.angularVelocity();
    const ParticleIndex i = bs.i[b], j = bs.j[b];
    const Vec3& nrm = fr.nrm;
    const Vec3 vrel = (vel[j] + omg[j].cross(fr.armJ)) - (vel[i] + omg[i].cross(fr.armI));
    const Vec3 du = vrel * dt;
    const Vec3 dus = du - nrm * nrm.dot(du);
    const Vec3 dth = (omg[j] - omg[i]) * dt;
    const double dtw = dth.dot(nrm);
    bs.shear[b] = rotateIntoPlane(bs.shear[b], nrm) + dus;
    bs.twist[b] += dtw;
    bs.bend[b] = rotateIntoPlane(bs.bend[b], nrm) + (dth - dtw * nrm);
}

/// Calls perBond(b, frame) for every active bond (in parallel above the threshold; each call
/// writes only its own bond's slots) and returns how many calls returned true.
template <class PerBond>
std::size_t overActiveBonds(State& st, const ParticleStore& ps, const BondStore& bs,
                            PerBond perBond) {
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    const int nt = st.threads;
    refreshActiveBonds(st, bs);
    const std::size_t na = st.activeBonds.size();
    std::size_t count = 0;
#pragma omp parallel for schedule(static) num_threads(nt) if (na > kParallelThreshold) \
    reduction(+ : count)
    for (std::size_t k = 0; k < na; ++k) {
        const BondIndex b = st.activeBonds[k];
        const ParticleIndex i = bs.i[b], j = bs.j[b];
        if (perBond(b, bondFrame(pos[i], pos[j], rad[i], rad[j]))) ++count;
    }
    return count;
}

}  // namespace

std::size_t computeBondForces(State& st, const ParticleStore& ps, const BondStore& bs) {
    return overActiveBonds(st, ps, bs, [&](BondIndex b, const BondFrame& fr) {
        return evaluateBond(st, bs, b, fr) == BondLoad::Failing;
    });
}

std::size_t advanceBondsAndComputeForces(State& st, const ParticleStore& ps, BondStore& bs,
                                         double dt) {
    return overActiveBonds(st, ps, bs, [&](BondIndex b, const BondFrame& fr) {
        advanceBond(bs, b, fr, ps, dt);
        return evaluateBond(st, bs, b, fr) == BondLoad::Failing;
    });
}

void addBondLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
    addIncidentLoads(st.bondIncidence, st.bondLoads, st.threads, force, torque);
}

void applyBondIncrements(State& st, const ParticleStore& ps, BondStore& bs, double dt) {
    overActiveBonds(st, ps, bs, [&](BondIndex b, const BondFrame& fr) {
        advanceBond(bs, b, fr, ps, dt);
        return false;
    });
}

}  // namespace agedem::engine::detail
