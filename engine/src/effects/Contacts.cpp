/// Particle-particle linear frictional contacts (PFC5 `linear`, docs/physics.md "contact
/// law"): normal force from the overlap, no tension; incremental shear force with Coulomb slip.

#include "../Effects.hpp"

namespace agedem::engine::detail {

namespace {

/// One touching pair's force on j and the torques, from the overlap and the stored shear.
void evaluateContact(State& st, std::size_t k, const ContactFrame& fr, double kn) {
    const double fn = kn * fr.overlap;
    const Vec3 fj = fn * fr.nrm + st.pairShear[k];
    st.pairNormal[k] = fn;
    st.pairForceJ[k] = fj;
    st.pairTorqueI[k] = fr.armI.cross(-fj);
    st.pairTorqueJ[k] = fr.armJ.cross(fj);
}

void clearContactForce(State& st, std::size_t k) {
    st.pairNormal[k] = 0.0;
    st.pairForceJ[k].setZero();
    st.pairTorqueI[k].setZero();
    st.pairTorqueJ[k].setZero();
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
            st.pairShear[k].setZero();
            clearContactForce(st, k);
        });
}

void addContactLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
    const std::size_t n = force.size();
    const int nt = st.threads;
    // Raw views, so that the compiler need not reload them after every store into force or
    // torque; each particle's sums are accumulated in the same order as its incidence list.
    const std::uint32_t* const start = st.pairIncidence.start.data();
    const std::uint32_t* const entries = st.pairIncidence.entries.data();
    const double* const normal = st.pairNormal.data();
    const Vec3* const forceJ = st.pairForceJ.data();
    const Vec3* const torqueI = st.pairTorqueI.data();
    const Vec3* const torqueJ = st.pairTorqueJ.data();
    Vec3* const f = force.data();
    Vec3* const t = torque.data();
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) {
        Vec3 fp = f[p], tp = t[p];
        for (std::uint32_t e = start[p]; e < start[p + 1]; ++e) {
            const std::uint32_t code = entries[e];
            const std::uint32_t k = code >> 1;
            if (normal[k] == 0.0) continue;
            if (code & 1u) {
                fp += forceJ[k];
                tp += torqueJ[k];
            } else {
                fp -= forceJ[k];
                tp += torqueI[k];
            }
        }
        f[p] = fp;
        t[p] = tp;
    }
}

void applyContactIncrements(State& st, const ParticleStore& ps, double dt) {
    overCandidatePairs(
        st, ps,
        [&](std::size_t k, const ContactFrame& fr, double kn) {
            advanceContact(st, k, fr, kn, ps, dt);
        },
        [&](std::size_t k) { st.pairShear[k].setZero(); });
}

}  // namespace agedem::engine::detail
