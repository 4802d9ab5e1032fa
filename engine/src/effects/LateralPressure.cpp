/// Lateral pressure on the side of a z-cylinder (docs/physics.md, "Lateral pressure").

#include "../Effects.hpp"
#include "../Log.hpp"

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

namespace agedem::engine::detail {

void assignLateralCarriers(State& st, const ParticleStore& ps) {
    const LateralPressure& lp = *st.lateral;
    const std::size_t n = ps.size();
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    st.lateralCarrier.clear();
    st.lateralCarrierMagnitude.clear();
    st.lateralArea = 0.0;
    if (n == 0) return;
    double rsum = 0.0, zLo = 1e300, zHi = -1e300;
    for (std::size_t p = 0; p < n; ++p) {
        rsum += rad[p];
        zLo = std::min(zLo, pos[p].z() - rad[p]);
        zHi = std::max(zHi, pos[p].z() + rad[p]);
    }
    const double diameter = 2.0 * rsum / static_cast<double>(n);
    const double shell = lp.shellDepth > 0.0 ? lp.shellDepth : 2.0 * diameter;
    // Cells about one mean diameter square over the side between the lowest and highest
    // particle surface: each cell is one patch of the side, carried by its outermost particle.
    const auto nTheta =
        static_cast<long>(std::max(8.0, std::round(2.0 * std::numbers::pi * lp.radius / diameter)));
    const auto nZ = static_cast<long>(std::max(1.0, std::round((zHi - zLo) / diameter)));
    const double dTheta = 2.0 * std::numbers::pi / static_cast<double>(nTheta);
    const double dZ = (zHi - zLo) / static_cast<double>(nZ);
    std::vector<long> best(static_cast<std::size_t>(nTheta * nZ), -1);
    std::vector<double> reach(best.size(), -1e300);
    // With bonds, only bonded particles carry the side: a loose particle (a rattler left by the
    // packing) would be pushed through the disk instead of loading it.
    const bool bonded = !st.bondIncidence.start.empty();
    for (std::size_t p = 0; p < n; ++p) {
        if (ps.fixed()[p]) continue;
        if (bonded && st.bondIncidence.start[p + 1] == st.bondIncidence.start[p]) continue;
        const double dx = pos[p].x() - lp.axisPoint.x(), dy = pos[p].y() - lp.axisPoint.y();
        const double rho = std::hypot(dx, dy);
        const double outer = rho + rad[p];
        if (outer < lp.radius - shell) continue;
        const double theta = std::atan2(dy, dx) + std::numbers::pi;  // [0, 2 pi]
        const long it = std::min(nTheta - 1, static_cast<long>(theta / dTheta));
        const long iz = std::clamp(static_cast<long>((pos[p].z() - zLo) / dZ), 0L, nZ - 1);
        const auto c = static_cast<std::size_t>(it * nZ + iz);
        // Ties go to the lower index, so the choice does not depend on loop order.
        if (outer > reach[c]) {
            reach[c] = outer;
            best[c] = static_cast<long>(p);
        }
    }
    const double cellArea = lp.radius * dTheta * dZ;
    std::unordered_map<long, std::size_t> slot;
    std::vector<double> area;
    for (const long p : best) {
        if (p < 0) continue;
        auto [it, added] = slot.try_emplace(p, st.lateralCarrier.size());
        if (added) {
            st.lateralCarrier.push_back(static_cast<ParticleIndex>(p));
            area.push_back(0.0);
        }
        area[it->second] += cellArea;
        st.lateralArea += cellArea;
    }
    // Each carrier is pushed towards the axis through its current position (a follower load:
    // no moment about the axis, whatever the disk's rotation, and a restoring net force when
    // the disk shifts off the axis). A pressure on a closed side exerts no net force, which
    // discrete carriers meet only approximately; magnitudes m = p A (1 + a . e_rho) with the
    // 2-vector a chosen so that they do at set-up (docs/physics.md, "Lateral pressure").
    const std::size_t m = st.lateralCarrier.size();
    std::vector<Eigen::Vector2d> e(m, Eigen::Vector2d::Zero());
    Eigen::Matrix2d mm = Eigen::Matrix2d::Zero();
    Eigen::Vector2d net = Eigen::Vector2d::Zero();
    for (std::size_t k = 0; k < m; ++k) {
        const Vec3& x = pos[st.lateralCarrier[k]];
        const Eigen::Vector2d q(x.x() - lp.axisPoint.x(), x.y() - lp.axisPoint.y());
        if (q.norm() > 0.0) e[k] = q / q.norm();
        mm += area[k] * e[k] * e[k].transpose();
        net += area[k] * e[k];
    }
    Eigen::Vector2d corr = Eigen::Vector2d::Zero();
    if (std::abs(mm.determinant()) > 0.0) corr = mm.lu().solve(-net);
    st.lateralCarrierMagnitude.assign(m, 0.0);
    for (std::size_t k = 0; k < m; ++k)
        st.lateralCarrierMagnitude[k] = lp.pressure * area[k] * (1.0 + corr.dot(e[k]));
}

void handOverDetachedLateralCarriers(State& st, const ParticleStore& ps, const BondStore& bs) {
    if (st.bondIncidence.start.empty()) return;
    const Incidence& inc = st.bondIncidence;
    auto attached = [&](std::size_t p) {
        for (std::uint32_t e = inc.start[p]; e < inc.start[p + 1]; ++e)
            if (bs.isActive(static_cast<BondIndex>(inc.entries[e] >> 1))) return true;
        return false;
    };
    const auto& pos = ps.position();
    for (std::size_t k = 0; k < st.lateralCarrier.size(); ++k) {
        const ParticleIndex p = st.lateralCarrier[k];
        if (st.lateralCarrierMagnitude[k] == 0.0 || attached(p)) continue;
        // A particle without bonds cannot pass the side's load into the disk: pushed on alone,
        // it would be driven through the disk (or out of it) instead of loading it. Its patch
        // goes to the nearest particle still in the bond network (ties to the lower index).
        long best = -1;
        double bestDistance2 = std::numeric_limits<double>::infinity();
        for (std::size_t q = 0; q < ps.size(); ++q) {
            if (q == p || ps.fixed()[q]) continue;
            const double d2 = (pos[q] - pos[p]).squaredNorm();
            if (d2 < bestDistance2 && attached(q)) {
                bestDistance2 = d2;
                best = static_cast<long>(q);
            }
        }
        if (best < 0) {
            st.lateralCarrierMagnitude[k] = 0.0;  // nothing bonded is left to carry the side
            engineLog().warn(
                "lateral pressure: carrier {} lost its last bond and no bonded "
                "particle is left to take its patch; that patch is unloaded",
                p);
        } else {
            st.lateralCarrier[k] = static_cast<ParticleIndex>(best);
            engineLog().debug(
                "lateral pressure: carrier {} lost its last bond; its patch "
                "goes to particle {}",
                p, best);
        }
    }
}

void addLateralPressure(const State& st, const ParticleStore& ps, std::vector<Vec3>& force) {
    const LateralPressure& lp = *st.lateral;
    const auto& pos = ps.position();
    for (std::size_t k = 0; k < st.lateralCarrier.size(); ++k) {
        const ParticleIndex p = st.lateralCarrier[k];
        const Vec3 q(pos[p].x() - lp.axisPoint.x(), pos[p].y() - lp.axisPoint.y(), 0.0);
        const double rho = q.norm();
        if (!(rho > 0.0)) continue;  // a carrier on the axis has no inward direction
        // Compression-positive pressure pushes the side towards the axis.
        force[p] -= (st.lateralCarrierMagnitude[k] / rho) * q;
    }
}

}  // namespace agedem::engine::detail
