/// Rigid planar walls: linear frictional particle-wall contacts (PFC5 `linear` ball-facet,
/// docs/physics.md "contact law"), with a shear history per particle and wall.

#include "../Effects.hpp"

namespace agedem::engine::detail {

void addWallLoads(State& st, const ParticleStore& ps, std::vector<Vec3>& force,
                  std::vector<Vec3>& torque) {
    const std::size_t n = ps.size();
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    const int nt = st.threads;
    for (auto& wd : st.walls) {
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
        for (std::size_t p = 0; p < n; ++p) {
            const double overlap = rad[p] - (pos[p] - wd.wall.point).dot(wd.wall.normal);
            if (overlap <= 0.0) {
                wd.normalForce[p] = 0.0;
                continue;
            }
            const double fn = Kernels::wallKn(wd.material, rad[p]) * overlap;
            const Vec3 fw = fn * wd.wall.normal + wd.shear[p];
            wd.normalForce[p] = fn;
            force[p] += fw;
            torque[p] += (-rad[p] * wd.wall.normal).cross(fw);
        }
    }
    // Summed in particle order (not per thread) so that the servo sees the same force whatever
    // the thread count.
    for (auto& wd : st.walls) {
        double sum = 0.0, stiff = 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            if (wd.normalForce[p] > 0.0) {
                sum += wd.normalForce[p];
                stiff += Kernels::wallKn(wd.material, rad[p]);
            }
        }
        wd.force = sum;
        wd.stiffness = stiff;
    }
}

void applyWallIncrements(State& st, const ParticleStore& ps, double dt) {
    const std::size_t n = ps.size();
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    const auto& vel = ps.velocity();
    const auto& omg = ps.angularVelocity();
    const int nt = st.threads;
    for (auto& wd : st.walls) {
        const Vec3 nw = wd.wall.normal;
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
        for (std::size_t p = 0; p < n; ++p) {
            const double overlap = rad[p] - (pos[p] - wd.wall.point).dot(nw);
            if (overlap <= 0.0) {
                wd.shear[p].setZero();
                continue;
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
        }
    }
}

}  // namespace agedem::engine::detail
