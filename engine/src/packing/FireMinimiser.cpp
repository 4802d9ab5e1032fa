/// FIRE minimisation of the soft-sphere packing energy with a radius servo (Bitzek et al.
/// 2006, PRL 97 170201; FIRE 2.0 ordering of Guenole et al. 2020).

#include "FireMinimiser.hpp"

#include <algorithm>
#include <cmath>

namespace agedem::engine::detail {

FireMinimiser::FireMinimiser(std::vector<Vec3> x, std::vector<double> nominal,
                             std::vector<Boundary> walls, double scale)
    : m_x(std::move(x)),
      m_nominal(std::move(nominal)),
      m_walls(std::move(walls)),
      m_scale(scale),
      m_r(m_x.size()),
      m_v(m_x.size(), Vec3::Zero()),
      m_f(m_x.size(), Vec3::Zero()) {
    applyScale();
    buildPairs();
}

FireMinimiser::Measures FireMinimiser::computeForces() {
    Measures m;
    std::fill(m_f.begin(), m_f.end(), Vec3::Zero());
    double sumContactForce = 0.0;
    std::size_t forceCount = 0;
    const std::size_t np = m_pi.size();
    for (std::size_t p = 0; p < np; ++p) {
        const std::uint32_t i = m_pi[p], j = m_pj[p];
        const Vec3 d = m_x[j] - m_x[i];
        const double cut = m_r[i] + m_r[j];
        const double d2 = d.squaredNorm();
        if (d2 >= cut * cut) continue;
        const double dist = std::sqrt(d2);
        const double overlap = cut - dist;
        // Coincident centres (only possible from the random start): push along x.
        const Vec3 n = dist > 1e-12 * cut ? Vec3(d / dist) : Vec3(Vec3::UnitX());
        // Harmonic energy 1/2 k overlap^2 with k proportional to the mean radius, like
        // PFC's linear contact kn = pi R E / 2 for equal spheres (docs/physics.md "contact law").
        const double rbar = 0.5 * cut;
        const double f = rbar * overlap;
        m_f[i] -= f * n;
        m_f[j] += f * n;
        sumContactForce += f;
        ++forceCount;
        ++m.contacts;
        m.pressure += overlap / rbar;
        const double rel = overlap / std::min(m_r[i], m_r[j]);
        m.sumPairRel += rel;
        m.maxPairRel = std::max(m.maxPairRel, rel);
    }
    const std::size_t n = m_x.size();
    for (const std::uint32_t i : m_nearWall) {
        for (const Boundary& w : m_walls) {
            Vec3 inward = Vec3::Zero();
            const double overlap = m_r[i] - w.distance(m_x[i], inward);
            if (overlap <= 0.0) continue;
            const double f = kWallStiffness * m_r[i] * overlap;
            m_f[i] += f * inward;
            sumContactForce += f;
            ++forceCount;
            m.maxWallRel = std::max(m.maxWallRel, overlap / m_r[i]);
        }
    }
    double sumUnbalanced = 0.0;
    for (std::size_t i = 0; i < n; ++i) sumUnbalanced += m_f[i].norm();
    m.pressure /= static_cast<double>(n);
    m.ratio = forceCount > 0 ? (sumUnbalanced / static_cast<double>(n)) /
                                   (sumContactForce / static_cast<double>(forceCount))
                             : 0.0;
    return m;
}

FireMinimiser::Measures FireMinimiser::minimise(double target, double ratioTol, double gain,
                                                double maxRate, long maxIter) {
    // FIRE parameters (Bitzek et al. 2006, standard values), in dimensionless time units.
    // With mass ~ r and stiffness ~ mean radius, the dynamical matrix is bounded by
    // 2 (Z r_bar / r + walls) ~ 30 (Gershgorin), so dt = 0.25 keeps omega dt ~ 1.4 < 2.
    constexpr double kDtMax = 0.25, kDtMin = 0.01, kFInc = 1.1, kFDec = 0.5;
    constexpr double kAlpha0 = 0.1, kFAlpha = 0.99;
    constexpr long kNMin = 5;
    const std::size_t n = m_x.size();
    const double nd = static_cast<double>(n);
    std::fill(m_v.begin(), m_v.end(), Vec3::Zero());
    double alpha = kAlpha0;
    long positive = 0;
    Measures m = computeForces();
    for (long it = 0; it < maxIter; ++it) {
        const double error = target - m.pressure;
        if (std::abs(error) < 0.1 * target && m.ratio < ratioTol) break;
        const double perParticle = std::max(static_cast<double>(m.contacts) / nd, 0.05);
        const double growth = std::clamp(gain * error / perParticle, -maxRate, maxRate);
        if (growth != 0.0) {
            m_scale *= 1.0 + growth;
            applyScale();
        }
        // Semi-implicit Euler with the FIRE mixing (Guenole et al. 2020, FIRE 2.0 ordering).
        double power = 0.0, vNorm2 = 0.0, aNorm2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 a = m_f[i] / m_r[i];
            m_v[i] += m_dt * a;
            power += m_f[i].dot(m_v[i]);
            vNorm2 += m_v[i].squaredNorm();
            aNorm2 += a.squaredNorm();
        }
        if (power > 0.0) {
            const double mix = aNorm2 > 0.0 ? alpha * std::sqrt(vNorm2 / aNorm2) : 0.0;
            for (std::size_t i = 0; i < n; ++i)
                m_v[i] = (1.0 - alpha) * m_v[i] + mix * (m_f[i] / m_r[i]);
            if (++positive > kNMin) {
                m_dt = std::min(m_dt * kFInc, kDtMax);
                alpha *= kFAlpha;
            }
        } else {
            positive = 0;
            m_dt = std::max(m_dt * kFDec, kDtMin);
            alpha = kAlpha0;
            for (std::size_t i = 0; i < n; ++i) {
                m_x[i] -= 0.5 * m_dt * m_v[i];
                m_v[i].setZero();
            }
        }
        double maxMove = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            m_x[i] += m_dt * m_v[i];
            maxMove =
                std::max(maxMove, (m_x[i] - m_xRef[i]).squaredNorm() / (m_rRef[i] * m_rRef[i]));
        }
        ++m_iterations;
        maybeRebuild(std::sqrt(maxMove));
        m = computeForces();
    }
    return m;
}

void FireMinimiser::scaleRadii(double factor) {
    m_scale *= factor;
    applyScale();
    maybeRebuild(maxRelativeMove());
}

double FireMinimiser::unloadShrink(double b) const {
    double s = 0.0;
    for (std::size_t p = 0; p < m_pi.size(); ++p) {
        const std::uint32_t i = m_pi[p], j = m_pj[p];
        const double sum = m_r[i] + m_r[j];
        const double overlap = sum - (m_x[j] - m_x[i]).norm();
        const double rMin = std::min(m_r[i], m_r[j]);
        if (overlap > b * rMin) s = std::max(s, (overlap - b * rMin) / (sum - b * rMin));
    }
    for (const std::uint32_t i : m_nearWall) {
        for (const Boundary& w : m_walls) {
            Vec3 inward = Vec3::Zero();
            const double overlap = m_r[i] - w.distance(m_x[i], inward);
            if (overlap > b * m_r[i])
                s = std::max(s, (overlap - b * m_r[i]) / (m_r[i] * (1.0 - b)));
        }
    }
    return s;
}

Eigen::Matrix3d FireMinimiser::stressTensor() const {
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    for (std::size_t p = 0; p < m_pi.size(); ++p) {
        const std::uint32_t i = m_pi[p], j = m_pj[p];
        const Vec3 d = m_x[j] - m_x[i];
        const double cut = m_r[i] + m_r[j];
        const double dist = d.norm();
        if (dist >= cut || dist <= 0.0) continue;
        const double f = 0.5 * cut * (cut - dist);
        s += (f / dist) * d * d.transpose();  // f dist n n^T
    }
    return s;
}

void FireMinimiser::applyScale() {
    for (std::size_t i = 0; i < m_r.size(); ++i) m_r[i] = m_scale * m_nominal[i];
}

double FireMinimiser::maxRelativeMove() const {
    double m = 0.0;
    for (std::size_t i = 0; i < m_x.size(); ++i)
        m = std::max(m, (m_x[i] - m_xRef[i]).squaredNorm() / (m_rRef[i] * m_rRef[i]));
    return std::sqrt(m);
}

void FireMinimiser::maybeRebuild(double maxRelMove) {
    const double growth = std::max(0.0, m_scale / m_scaleRef - 1.0);
    if (maxRelMove + growth * (1.0 + kSkin) >= 0.9 * kSkin) buildPairs();
}

void FireMinimiser::buildPairs() {
    double rMax = 0.0;
    for (double r : m_r) rMax = std::max(rMax, r);
    m_grid.build(m_x, 2.0 * rMax * (1.0 + kSkin));
    m_pi.clear();
    m_pj.clear();
    m_grid.forEachCandidatePair([&](std::uint32_t i, std::uint32_t j) {
        const double cut = (m_r[i] + m_r[j]) * (1.0 + kSkin);
        if ((m_x[j] - m_x[i]).squaredNorm() < cut * cut) {
            m_pi.push_back(i);
            m_pj.push_back(j);
        }
    });
    // Particles that may touch a boundary before the next rebuild (same skin argument as
    // for pairs: inward distance >= r (1 + 2 skin) at the build cannot close in time).
    m_nearWall.clear();
    for (std::size_t i = 0; i < m_x.size(); ++i) {
        for (const Boundary& w : m_walls) {
            Vec3 inward = Vec3::Zero();
            if (w.distance(m_x[i], inward) < m_r[i] * (1.0 + 2.0 * kSkin)) {
                m_nearWall.push_back(static_cast<std::uint32_t>(i));
                break;
            }
        }
    }
    m_xRef = m_x;
    m_rRef = m_r;
    m_scaleRef = m_scale;
    ++m_rebuilds;
}

}  // namespace agedem::engine::detail
