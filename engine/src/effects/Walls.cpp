/// Rigid planar walls: linear frictional particle-wall contacts (PFC5 `linear` ball-facet,
/// docs/physics.md "contact law"), with a shear history per particle and wall.

#include "../Effects.hpp"

namespace agedem::engine::detail {

namespace {

/// Calls perParticle(p) for the particles a wall pass visits (in parallel above the
/// threshold; each call writes only its own particle's slots). Candidates are ascending, so
/// either scope visits particles in storage order.
template <class PerParticle>
void overWallParticles(const State& st, const State::WallData& wd, std::size_t n, WallScope scope,
                       PerParticle perParticle) {
    const int nt = st.threads;
    if (scope == WallScope::AllParticles) {
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
        for (std::size_t p = 0; p < n; ++p) perParticle(p);
        return;
    }
    const std::size_t m = wd.candidates.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (m > kParallelThreshold)
    for (std::size_t k = 0; k < m; ++k) perParticle(wd.candidates[k]);
}

}  // namespace

void rebuildWallCandidates(State::WallData& wd, const std::vector<Vec3>& x,
                           const std::vector<double>& rad, double skin) {
    // The same reach as a candidate pair's (a gap below the skin), measured with the overlap
    // of the force law: nothing moves by more than half the skin before the next build, the
    // wall included, so a particle further away cannot touch the wall before it.
    wd.candidates.clear();
    for (std::size_t p = 0; p < x.size(); ++p) {
        const double overlap = rad[p] - (x[p] - wd.refPoint).dot(wd.refNormal);
        if (overlap > -skin) {
            wd.candidates.push_back(static_cast<ParticleIndex>(p));
        } else {
            wd.shear[p].setZero();
            wd.normalForce[p] = 0.0;
        }
    }
}

void addWallLoads(State& st, const ParticleStore& ps, std::vector<Vec3>& force,
                  std::vector<Vec3>& torque, WallScope scope) {
    const std::size_t n = ps.size();
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    for (auto& wd : st.walls) {
        overWallParticles(st, wd, n, scope, [&](std::size_t p) {
            const double overlap = rad[p] - (pos[p] - wd.wall.point).dot(wd.wall.normal);
            if (overlap <= 0.0) {
                wd.normalForce[p] = 0.0;
                return;
            }
            const double fn = Kernels::wallKn(wd.material, rad[p]) * overlap;
            const Vec3 fw = fn * wd.wall.normal + wd.shear[p];
            wd.normalForce[p] = fn;
            force[p] += fw;
            torque[p] += (-rad[p] * wd.wall.normal).cross(fw);
        });
    }
    // Summed in particle order (not per thread) so that the servo sees the same force whatever
    // the thread count; the particles a candidate pass leaves out have no normal force.
    for (auto& wd : st.walls) {
        double sum = 0.0, stiff = 0.0;
        auto add = [&](std::size_t p) {
            if (wd.normalForce[p] > 0.0) {
                sum += wd.normalForce[p];
                stiff += Kernels::wallKn(wd.material, rad[p]);
            }
        };
        if (scope == WallScope::AllParticles)
            for (std::size_t p = 0; p < n; ++p) add(p);
        else
            for (const ParticleIndex p : wd.candidates) add(p);
        wd.force = sum;
        wd.stiffness = stiff;
    }
}

void applyWallIncrements(State& st, const ParticleStore& ps, double dt, WallScope scope) {
    const std::size_t n = ps.size();
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    const auto& vel = ps.velocity();
    const auto& omg = ps.angularVelocity();
    for (auto& wd : st.walls) {
        const Vec3 nw = wd.wall.normal;
        overWallParticles(st, wd, n, scope, [&](std::size_t p) {
            const double overlap = rad[p] - (pos[p] - wd.wall.point).dot(nw);
            if (overlap <= 0.0) {
                wd.shear[p].setZero();
                return;
            }
            const Vec3 arm = -rad[p] * nw;
            // Relative velocity of the wall's contact point with respect to the particle's.
            const Vec3 vrel = wd.wall.velocity - (vel[p] + omg[p].cross(arm));
            const Vec3 du = vrel * dt;
            const double kn = Kernels::wallKn(wd.material, rad[p]);
            const double ks = kn / wd.material.stiffnessRatio;
            Vec3 fs = rotateIntoPlane(wd.shear[p], nw) + ks * (du - nw * nw.dot(du));
            const double limit = wd.material.friction * kn * overlap;  // Coulomb: |Fs| <= mu Fn
            const double fsn = fs.norm();
            if (fsn > limit) fs *= limit / fsn;
            wd.shear[p] = fs;
        });
    }
}

}  // namespace agedem::engine::detail
