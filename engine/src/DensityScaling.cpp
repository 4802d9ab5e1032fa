/// Inverse masses and inertias of the particles: physical, or density-scaled so that the step
/// is stable (PFC manual, "density scaling"; docs/physics.md "damping and density scaling").
/// Density scaling changes the path to equilibrium, not the equilibrium.

#include "Effects.hpp"

#include <agedem/engine/ParallelBond.hpp>

namespace agedem::engine::detail {

void refreshInertia(State& st, const ParticleStore& ps, const BondStore* bonds,
                    const IntegratorSettings& is) {
    const std::size_t n = ps.size();
    st.invMass.assign(n, 0.0);
    st.invInertia.assign(n, 0.0);
    if (!is.densityScaling) {
        for (std::size_t p = 0; p < n; ++p) {
            if (ps.fixed()[p]) continue;
            st.invMass[p] = 1.0 / ps.mass()[p];
            st.invInertia[p] = 1.0 / ps.inertia()[p];
        }
        return;
    }
    // m_p = s k_p dt^2 with k_p the summed (Gershgorin row-sum) stiffness of everything that
    // can act on p before the next rebuild: an upper bound of the largest eigenvalue, so that
    // omega dt <= sqrt(2 / s) for every mode.
    std::vector<double> ktr(n, 0.0), krot(n, 0.0);
    const auto& rad = ps.radius();
    if (bonds) {
        for (std::size_t b = 0; b < bonds->size(); ++b) {
            if (!bonds->isActive(static_cast<BondIndex>(b))) continue;
            const auto sec = pbond::section(bonds->radius[b]);
            const double kn = bonds->knBar[b] * sec.area, ks = bonds->ksBar[b] * sec.area;
            const double kr = bonds->knBar[b] * sec.inertia + bonds->ksBar[b] * sec.polar;
            for (const ParticleIndex p : {bonds->i[b], bonds->j[b]}) {
                ktr[p] += kn + ks;
                krot[p] += kr + ks * rad[p] * rad[p];
            }
        }
    }
    if (st.contactMaterial) {
        const auto& m = *st.contactMaterial;
        for (std::size_t k = 0; k < st.pairI.size(); ++k) {
            const ParticleIndex i = st.pairI[k], j = st.pairJ[k];
            const double kn = Kernels::pairKn(m, rad[i], rad[j]);
            const double ks = kn / m.stiffnessRatio;
            for (const ParticleIndex p : {i, j}) {
                ktr[p] += kn + ks;
                krot[p] += ks * rad[p] * rad[p];
            }
        }
    }
    for (auto& w : st.walls) {
        const double reach = 2.0 * st.skin;
        w.reachStiffness = 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            const double gap = (ps.position()[p] - w.wall.point).dot(w.wall.normal) - rad[p];
            if (gap > reach) continue;
            const double kn = Kernels::wallKn(w.material, rad[p]);
            const double ks = kn / w.material.stiffnessRatio;
            w.reachStiffness += kn;
            ktr[p] += kn + ks;
            krot[p] += ks * rad[p] * rad[p];
        }
    }
    const double dt2 = st.dt * st.dt;
    for (std::size_t p = 0; p < n; ++p) {
        if (ps.fixed()[p]) continue;
        // An isolated particle keeps its physical inertia (it only matters under gravity).
        const double m = ktr[p] > 0.0 ? is.massSafety * ktr[p] * dt2 : ps.mass()[p];
        const double i = krot[p] > 0.0 ? is.massSafety * krot[p] * dt2 : ps.inertia()[p];
        st.invMass[p] = 1.0 / m;
        st.invInertia[p] = 1.0 / i;
    }
}

}  // namespace agedem::engine::detail
