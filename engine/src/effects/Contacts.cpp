/// Particle-particle linear frictional contacts (PFC5 `linear`, docs/physics.md "contact
/// law"): normal force from the overlap, no tension; incremental shear force with Coulomb slip.

#include "../Effects.hpp"

#include <bit>
#include <cstdint>

namespace agedem::engine::detail {

namespace {

/// One touching pair's force on j and the torques, from the overlap and the stored shear.
void evaluateContact(State& st, std::size_t k, const ContactFrame& fr, double kn) {
    const double fn = kn * fr.overlap;
    const Vec3 fj = fn * fr.nrm + st.pairShear[k];
    st.pairNormal[k] = fn;
    storeIncidentLoads(st.pairIncidence, st.pairLoads, k, fj, fr.armI.cross(-fj),
                       fr.armJ.cross(fj));
}

/// Most candidate pairs are apart and stay apart from cycle to cycle: their slots are already
/// zero, so they are read and not written (a store would dirty four cache lines per pair).
void clearContactForce(State& st, std::size_t k) {
    if (st.pairNormal[k] == 0.0) return;  // zero since it came apart, or since the last rebuild
    st.pairNormal[k] = 0.0;
    clearIncidentLoads(st.pairIncidence, st.pairLoads, k);
}

void clearContactShear(State& st, std::size_t k) {
    // Bit patterns, so that a -0.0 left by the last touch is cleared to +0.0 as a store would.
    Vec3& fs = st.pairShear[k];
    const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    if ((bits(fs.x()) | bits(fs.y()) | bits(fs.z())) != 0) fs.setZero();
}

/// Incremental shear force of one touching pair over dt, with Coulomb slip.
void advanceContact(State& st, std::size_t k, const ContactFrame& fr, double kn,
                    const ParticleStore& ps, double dt) {
    const auto& vel = ps.velocity();
    const auto& omg = ps.angularVelocity();
    const ParticleIndex i = st.pairI[k], j = st.pairJ[k];
    const ContactMaterial& cm = *st.contactMaterial;
    const Vec3& nrm = fr.nrm;
    const Vec3 vrel = (vel[j] + omg[j].cross(fr.armJ)) - (vel[i] + omg[i].cross(fr.armI));
    const Vec3 du = vrel * dt;
    const double ks = kn / cm.stiffnessRatio;
    Vec3 fs = rotateIntoPlane(st.pairShear[k], nrm) - ks * (du - nrm * nrm.dot(du));
    const double limit = cm.friction * kn * fr.overlap;  // Coulomb: |Fs| <= mu Fn
    const double fsn = fs.norm();
    if (fsn > limit) fs *= limit / fsn;
    st.pairShear[k] = fs;
}

/// Calls touching(k, frame, kn) for every candidate pair that overlaps and apart(k) for every
/// other one (in parallel above the threshold; each call writes only its own pair's slots).
template <class Touching, class Apart>
void overCandidatePairs(State& st, const ParticleStore& ps, Touching touching, Apart apart) {
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    const int nt = st.threads;
    const ContactMaterial& cm = *st.contactMaterial;
    const std::size_t m = st.pairI.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (m > kParallelThreshold)
    for (std::size_t k = 0; k < m; ++k) {
        const ParticleIndex i = st.pairI[k], j = st.pairJ[k];
        const ContactFrame fr = contactFrame(pos[i], pos[j], rad[i], rad[j]);
        if (fr.overlap <= 0.0)
            apart(k);
        else
            touching(k, fr, Kernels::pairKn(cm, rad[i], rad[j]));
    }
}

}  // namespace

void computeContactForces(State& st, const ParticleStore& ps) {
    overCandidatePairs(
        st, ps,
        [&](std::size_t k, const ContactFrame& fr, double kn) { evaluateContact(st, k, fr, kn); },
        [&](std::size_t k) { clearContactForce(st, k); });
}

void advanceContactsAndComputeForces(State& st, const ParticleStore& ps, double dt) {
    overCandidatePairs(
        st, ps,
        [&](std::size_t k, const ContactFrame& fr, double kn) {
            advanceContact(st, k, fr, kn, ps, dt);
            evaluateContact(st, k, fr, kn);
        },
        [&](std::size_t k) {
            clearContactShear(st, k);
            clearContactForce(st, k);
        });
}

void addContactLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
    // A pair apart adds its zero slots too, which adds exactly nothing (addIncidentLoads).
    addIncidentLoads(st.pairIncidence, st.pairLoads, st.threads, force, torque);
}

void applyContactIncrements(State& st, const ParticleStore& ps, double dt) {
    overCandidatePairs(
        st, ps,
        [&](std::size_t k, const ContactFrame& fr, double kn) {
            advanceContact(st, k, fr, kn, ps, dt);
        },
        [&](std::size_t k) { clearContactShear(st, k); });
}

}  // namespace agedem::engine::detail
