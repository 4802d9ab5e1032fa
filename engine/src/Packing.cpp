/// Packing generator: seeded placement, servo-controlled soft-sphere growth minimised with FIRE,
/// final uniform shrink to the overlap bound. See Packing.hpp for the contract.

#include <agedem/engine/NeighbourGrid.hpp>
#include <agedem/engine/Packing.hpp>
#include <agedem/engine/Random.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>

namespace agedem::engine {

namespace {

constexpr double kPi = std::numbers::pi;
// Radius servo (see Relaxer::minimise): fraction of the pressure error corrected per FIRE
// iteration (slow against the ~100-iteration relaxation time of a jammed packing, so the
// servo does not oscillate), and the largest relative growth per iteration (overlaps created
// per iteration stay ~1e-4 of a radius, removed within a few iterations while unjammed).
// Gain 0.002 was the fastest of 0.001-0.01 on an 8000-particle box (17k vs 22k-43k iterations).
constexpr double kServoGain = 0.002;
constexpr double kMaxGrowthRate = 2e-4;

[[noreturn]] void reject(const std::string& name, const std::string& what, double value) {
    std::ostringstream os;
    os << name << ": " << what << ", got " << value;
    throw ParameterError(os.str());
}
void checkPositive(const std::string& name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) reject(name, "must be > 0", v);
}
void checkFinite(const std::string& name, const Vec3& v) {
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(v[k])) reject(name, "must be finite", v[k]);
}
void checkOpenRange(const std::string& name, double v, double lo, double hi) {
    if (!(v > lo && v < hi)) {
        std::ostringstream os;
        os << "must be in (" << lo << ", " << hi << ")";
        reject(name, os.str(), v);
    }
}

/// One soft boundary of a domain. Overlap of a sphere (x, r): r - inward distance.
struct Boundary {
    enum class Kind : std::uint8_t { Plane, SphereInside, CylinderInside };
    Kind kind = Kind::Plane;
    Vec3 point = Vec3::Zero();    // plane point / sphere or cylinder centre, m
    Vec3 normal = Vec3::UnitZ();  // plane: inward unit normal
    double radius = 0.0;          // sphere / cylinder radius, m

    /// Inward distance of x from this boundary (m) and the inward unit normal at x.
    double distance(const Vec3& x, Vec3& inward) const {
        switch (kind) {
            case Kind::Plane:
                inward = normal;
                return (x - point).dot(normal);
            case Kind::SphereInside: {
                const Vec3 d = x - point;
                const double r = d.norm();
                inward = r > 0.0 ? Vec3(-d / r) : Vec3(-Vec3::UnitZ());
                return radius - r;
            }
            case Kind::CylinderInside: {
                const Vec3 d(x[0] - point[0], x[1] - point[1], 0.0);
                const double r = d.norm();
                inward = r > 0.0 ? Vec3(-d / r) : Vec3(-Vec3::UnitX());
                return radius - r;
            }
        }
        return 0.0;
    }
};

Boundary plane(const Vec3& p, const Vec3& n) {
    Boundary b;
    b.kind = Boundary::Kind::Plane;
    b.point = p;
    b.normal = n;
    return b;
}

std::vector<Boundary> boundariesOf(const PackingDomain& domain) {
    std::vector<Boundary> out;
    if (const auto* box = std::get_if<BoxDomain>(&domain)) {
        for (int k = 0; k < 3; ++k) {
            out.push_back(plane(box->lo, Vec3::Unit(k)));
            out.push_back(plane(box->hi, -Vec3::Unit(k)));
        }
    } else if (const auto* cyl = std::get_if<CylinderDomain>(&domain)) {
        Boundary side;
        side.kind = Boundary::Kind::CylinderInside;
        side.point = cyl->centre;
        side.radius = cyl->radius;
        out.push_back(side);
        const Vec3 half(0.0, 0.0, 0.5 * cyl->height);
        out.push_back(plane(cyl->centre - half, Vec3::UnitZ()));
        out.push_back(plane(cyl->centre + half, -Vec3::UnitZ()));
    } else {
        // A hemisphere is the intersection of a ball and a half-space.
        const auto& h = std::get<HemisphereDomain>(domain);
        Boundary dome;
        dome.kind = Boundary::Kind::SphereInside;
        dome.point = h.centre;
        dome.radius = h.radius;
        out.push_back(dome);
        out.push_back(plane(h.centre, h.domeUp ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ())));
    }
    return out;
}

void boundingBox(const PackingDomain& domain, Vec3& lo, Vec3& hi) {
    if (const auto* box = std::get_if<BoxDomain>(&domain)) {
        lo = box->lo;
        hi = box->hi;
    } else if (const auto* cyl = std::get_if<CylinderDomain>(&domain)) {
        const Vec3 e(cyl->radius, cyl->radius, 0.5 * cyl->height);
        lo = cyl->centre - e;
        hi = cyl->centre + e;
    } else {
        const auto& h = std::get<HemisphereDomain>(domain);
        const Vec3 e = Vec3::Constant(h.radius);
        lo = h.centre - e;
        hi = h.centre + e;
        if (h.domeUp)
            lo[2] = h.centre[2];
        else
            hi[2] = h.centre[2];
    }
}

void validateDomain(const PackingDomain& domain) {
    if (const auto* box = std::get_if<BoxDomain>(&domain)) {
        checkFinite("packing.box.lo", box->lo);
        checkFinite("packing.box.hi", box->hi);
        for (int k = 0; k < 3; ++k)
            if (!(box->hi[k] > box->lo[k]))
                reject("packing.box.hi", "must be > packing.box.lo in every component",
                       box->hi[k] - box->lo[k]);
    } else if (const auto* cyl = std::get_if<CylinderDomain>(&domain)) {
        checkFinite("packing.cylinder.centre", cyl->centre);
        checkPositive("packing.cylinder.radius", cyl->radius);
        checkPositive("packing.cylinder.height", cyl->height);
    } else {
        const auto& h = std::get<HemisphereDomain>(domain);
        checkFinite("packing.hemisphere.centre", h.centre);
        checkPositive("packing.hemisphere.radius", h.radius);
    }
}

void validateField(const RadiusField& f) {
    if (f.kind == RadiusField::Kind::Uniform) {
        checkPositive("packing.radius.radius", f.radius);
    } else {
        checkPositive("packing.radius.nearRadius", f.nearRadius);
        checkPositive("packing.radius.farRadius", f.farRadius);
        checkPositive("packing.radius.length", f.length);
        checkPositive("packing.radius.exponent", f.exponent);
        checkFinite("packing.radius.origin", f.origin);
        if (f.kind == RadiusField::Kind::Planar) {
            checkFinite("packing.radius.normal", f.normal);
            checkPositive("packing.radius.normal (length)", f.normal.norm());
        }
    }
    if (!(f.relativeSpread >= 0.0 && f.relativeSpread < 1.0))
        reject("packing.radius.relativeSpread", "must be in [0, 1)", f.relativeSpread);
}

void validateSpec(const PackingSpec& s) {
    validateDomain(s.domain);
    validateField(s.radius);
    checkOpenRange("packing.porosity", s.porosity, 0.0, 1.0);
    if (!(s.maxOverlapFraction > 0.0 && s.maxOverlapFraction <= 0.1))
        reject("packing.maxOverlapFraction", "must be in (0, 0.1]", s.maxOverlapFraction);
    if (!(s.jammedOverlap > 0.0 && s.jammedOverlap <= 0.05))
        reject("packing.jammedOverlap", "must be in (0, 0.05]", s.jammedOverlap);
    if (!(s.contactGapFraction >= 0.0) || !std::isfinite(s.contactGapFraction))
        reject("packing.contactGapFraction", "must be >= 0", s.contactGapFraction);
    checkOpenRange("packing.forceRatio", s.forceRatio, 0.0, 1.0);
    if (s.maxIterations <= 0)
        reject("packing.maxIterations", "must be > 0", static_cast<double>(s.maxIterations));
    if (s.count > 50'000'000)
        reject("packing.count", "must be <= 5e7", static_cast<double>(s.count));
}

/// Smallest / largest eigenvalue of a symmetric 3x3 tensor (0 when the largest is not > 0).
double isotropy(const Eigen::Matrix3d& t) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(t, Eigen::EigenvaluesOnly);
    const Eigen::Vector3d ev = es.eigenvalues();  // ascending
    return ev[2] > 0.0 ? ev[0] / ev[2] : 0.0;
}

/// The soft-sphere system being grown and relaxed. Dimensionless FIRE time; particle "mass"
/// proportional to its radius so that every particle has the same contact frequency whatever
/// its size (a density scaling: only the path to the minimum changes, not the minimum).
class Relaxer {
  public:
    Relaxer(std::vector<Vec3> x, std::vector<double> nominal, std::vector<Boundary> walls,
            double scale)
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

    /// Forces for the current state and the aggregate measures of the last evaluation.
    struct Measures {
        double pressure = 0.0;     // sum over pairs of overlap / mean pair radius, per particle
        double ratio = 0.0;        // mean |F_i| / mean contact force (0 without contacts)
        std::size_t contacts = 0;  // overlapping pairs
        double maxPairRel = 0.0;   // max overlap / min(r1, r2)
        double maxWallRel = 0.0;   // max boundary overlap / r
        double sumPairRel = 0.0;   // sum overlap / min(r1, r2) over overlapping pairs
    };

    Measures computeForces() {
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
            // PFC's linear contact kn = pi R E / 2 for equal spheres (physics.md 2).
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

    /// FIRE minimisation with a radius servo: every iteration the common radius scale grows by
    /// clamp(gain (target - P) / max(contacts per particle, 0.05), -maxRate, maxRate), the
    /// discrete analogue of PFC's radius expansion to a target isotropic stress. A uniform
    /// growth g raises every contact's overlap / mean radius by ~g, so dP/dg ~ contacts per
    /// particle and gain is the fraction of the pressure error corrected per iteration.
    /// Stops when |P - target| < 10 % of target and the force ratio is below ratioTol, or after
    /// maxIter iterations. Returns the last measures.
    Measures minimise(double target, double ratioTol, double gain, double maxRate, long maxIter) {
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

    /// Multiplies every radius by factor (> 0).
    void scaleRadii(double factor) {
        m_scale *= factor;
        applyScale();
        maybeRebuild(maxRelativeMove());
    }

    /// Smallest common shrink s that brings every overlap to <= b (relative); 0 if none exceeds.
    double unloadShrink(double b) const {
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

    Eigen::Matrix3d stressTensor() const {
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

    const std::vector<Vec3>& positions() const { return m_x; }
    const std::vector<double>& radii() const { return m_r; }
    double scale() const { return m_scale; }
    long iterations() const { return m_iterations; }
    double dt() const { return m_dt; }
    long rebuilds() const { return m_rebuilds; }

  private:
    // Verlet-list skin, relative to the pair's radii: a pair is listed when its centre distance
    // is below (r1 + r2)(1 + skin).
    static constexpr double kSkin = 0.25;
    // Boundary stiffness relative to a pair of equal spheres: stiffer walls keep boundary
    // overlaps ~4x below pair overlaps, so that the final shrink (which reduces a boundary
    // overlap by s r but a pair overlap by ~2 s r) is set by the pairs.
    static constexpr double kWallStiffness = 4.0;

    void applyScale() {
        for (std::size_t i = 0; i < m_r.size(); ++i) m_r[i] = m_scale * m_nominal[i];
    }

    double maxRelativeMove() const {
        double m = 0.0;
        for (std::size_t i = 0; i < m_x.size(); ++i)
            m = std::max(m, (m_x[i] - m_xRef[i]).squaredNorm() / (m_rRef[i] * m_rRef[i]));
        return std::sqrt(m);
    }

    /// A pair absent from the list (distance >= (r1 + r2)(1 + skin) at build) can only touch
    /// once D + g >= skin, with D the largest displacement / radius and g the radius growth
    /// since the build; rebuild before that.
    void maybeRebuild(double maxRelMove) {
        const double growth = std::max(0.0, m_scale / m_scaleRef - 1.0);
        if (maxRelMove + growth * (1.0 + kSkin) >= 0.9 * kSkin) buildPairs();
    }

    void buildPairs() {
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

    std::vector<Vec3> m_x;
    std::vector<double> m_nominal;
    std::vector<Boundary> m_walls;
    double m_scale;
    std::vector<double> m_r;
    std::vector<Vec3> m_v, m_f;
    std::vector<Vec3> m_xRef;
    std::vector<double> m_rRef;
    double m_scaleRef = 1.0;
    std::vector<std::uint32_t> m_pi, m_pj;
    std::vector<std::uint32_t> m_nearWall;
    NeighbourGrid m_grid;
    double m_dt = 0.05;
    long m_iterations = 0;
    long m_rebuilds = 0;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Domains and radius fields

double domainVolume(const PackingDomain& domain) {
    if (const auto* box = std::get_if<BoxDomain>(&domain)) return (box->hi - box->lo).prod();
    if (const auto* cyl = std::get_if<CylinderDomain>(&domain))
        return kPi * cyl->radius * cyl->radius * cyl->height;
    const auto& h = std::get<HemisphereDomain>(domain);
    return 2.0 / 3.0 * kPi * h.radius * h.radius * h.radius;
}

bool domainContains(const PackingDomain& domain, const Vec3& x, double margin) {
    for (const Boundary& b : boundariesOf(domain)) {
        Vec3 inward = Vec3::Zero();
        if (b.distance(x, inward) < margin) return false;
    }
    return true;
}

Vec3 hemispherePole(const HemisphereDomain& h) {
    checkPositive("packing.hemisphere.radius", h.radius);
    return h.centre + (h.domeUp ? h.radius : -h.radius) * Vec3::UnitZ();
}

RadiusField RadiusField::uniform(double radius, double relativeSpread) {
    RadiusField f;
    f.kind = Kind::Uniform;
    f.radius = radius;
    f.relativeSpread = relativeSpread;
    return f;
}

RadiusField RadiusField::radial(const Vec3& origin, double nearRadius, double farRadius,
                                double length, double exponent, double relativeSpread) {
    RadiusField f;
    f.kind = Kind::Radial;
    f.origin = origin;
    f.nearRadius = nearRadius;
    f.farRadius = farRadius;
    f.length = length;
    f.exponent = exponent;
    f.relativeSpread = relativeSpread;
    return f;
}

RadiusField RadiusField::planar(const Vec3& origin, const Vec3& normal, double nearRadius,
                                double farRadius, double length, double exponent,
                                double relativeSpread) {
    RadiusField f = radial(origin, nearRadius, farRadius, length, exponent, relativeSpread);
    f.kind = Kind::Planar;
    f.normal = normal;
    return f;
}

double RadiusField::at(const Vec3& x) const {
    if (kind == Kind::Uniform) return radius;
    const double dist = kind == Kind::Radial ? (x - origin).norm()
                                             : std::abs((x - origin).dot(normal.normalized()));
    const double t = std::min(dist / length, 1.0);
    return nearRadius + (farRadius - nearRadius) * std::pow(t, exponent);
}

double RadiusField::minRadius() const {
    return kind == Kind::Uniform ? radius : std::min(nearRadius, farRadius);
}
double RadiusField::maxRadius() const {
    return kind == Kind::Uniform ? radius : std::max(nearRadius, farRadius);
}

// ---------------------------------------------------------------------------------------------
// Generation

PackingResult generatePacking(const PackingSpec& spec) {
    const auto start = std::chrono::steady_clock::now();
    validateSpec(spec);

    const double volume = domainVolume(spec.domain);
    const double solidTarget = (1.0 - spec.porosity) * volume;
    const RadiusField& field = spec.radius;
    Vec3 lo, hi;
    boundingBox(spec.domain, lo, hi);
    const std::vector<Boundary> walls = boundariesOf(spec.domain);

    // 1. Placement. Candidate centres uniform in the bounding box, kept when inside the domain
    //    and with probability (r_min / r(x))^3, i.e. number density ~ 1 / r(x)^3: the local
    //    solid fraction is then uniform whatever the grading.
    PortableRng rng(spec.seed);  // raw mt19937_64 bits mapped to [0, 1) (Random.hpp)
    std::vector<Vec3> x;
    std::vector<double> r;
    double solid = 0.0;
    const double rFieldMin = field.minRadius();
    const auto wanted = [&] {
        return spec.count > 0 ? x.size() < spec.count : solid < solidTarget;
    };
    // Reject absurd requests before looping (e.g. a radius field far smaller than the domain).
    {
        const double estimate =
            spec.count > 0 ? static_cast<double>(spec.count)
                           : solidTarget / (4.0 / 3.0 * kPi * rFieldMin * rFieldMin * rFieldMin);
        if (estimate > 5e7)
            reject("packing.radius", "gives more than 5e7 particles in the domain", estimate);
    }
    long draws = 0;
    while (wanted()) {
        Vec3 p;
        for (int k = 0; k < 3; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform();
        const double u = rng.uniform();
        const double spreadU = rng.uniform();
        if (++draws > 2'000'000'000L)
            reject("packing.radius", "acceptance too small to place particles",
                   static_cast<double>(x.size()));
        if (!domainContains(spec.domain, p)) continue;
        const double rNominal = field.at(p);
        const double q = rFieldMin / rNominal;
        if (u >= q * q * q) continue;
        const double ri = rNominal * (1.0 + field.relativeSpread * (2.0 * spreadU - 1.0));
        x.push_back(p);
        r.push_back(ri);
        solid += 4.0 / 3.0 * kPi * ri * ri * ri;
    }
    if (x.size() < 2) reject("packing.count", "must give at least 2 particles", 0.0);
    // Nominal scale: with a fixed count the field is rescaled so that the solid volume matches
    // the expected porosity.
    const double nominalScale = spec.count > 0 ? std::cbrt(solidTarget / solid) : 1.0;
    for (double& ri : r) ri *= nominalScale;

    // Locality: order particles along cells of a coarse grid (z, y, x), deterministic.
    {
        double rMax = 0.0;
        for (double ri : r) rMax = std::max(rMax, ri);
        const double cell = 4.0 * rMax;
        const auto nx = static_cast<std::uint64_t>((hi[0] - lo[0]) / cell) + 1;
        const auto ny = static_cast<std::uint64_t>((hi[1] - lo[1]) / cell) + 1;
        std::vector<std::uint64_t> key(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) {
            const auto cx = static_cast<std::uint64_t>(std::max(0.0, (x[i][0] - lo[0]) / cell));
            const auto cy = static_cast<std::uint64_t>(std::max(0.0, (x[i][1] - lo[1]) / cell));
            const auto cz = static_cast<std::uint64_t>(std::max(0.0, (x[i][2] - lo[2]) / cell));
            key[i] = cx + nx * (cy + ny * cz);
        }
        std::vector<std::size_t> order(x.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
        std::vector<Vec3> xs(x.size());
        std::vector<double> rs(r.size());
        for (std::size_t i = 0; i < order.size(); ++i) {
            xs[i] = x[order[i]];
            rs[i] = r[order[i]];
        }
        x.swap(xs);
        r.swap(rs);
    }

    // 2. Growth from a loose start (solid fraction 0.25) to the jammed target pressure: a servo
    //    on the common radius scale, like PFC's radius-expansion genesis, with a FIRE
    //    minimisation after every step.
    const double phiNominal =
        std::min(0.999, solid * nominalScale * nominalScale * nominalScale / volume);
    const double startScale = std::cbrt(std::min(1.0, 0.25 / phiNominal));
    Relaxer relax(std::move(x), std::move(r), walls, startScale);
    const double n = static_cast<double>(relax.radii().size());
    // Target pressure: sum over contacts of overlap / mean radius per particle, with an
    // isostatic coordination ~6 (3 contacts per particle) at the requested mean overlap.
    const double target = 3.0 * spec.jammedOverlap;
    PackingStats stats;
    Relaxer::Measures m;
    bool done = false;
    while (relax.iterations() < spec.maxIterations) {
        // Chunks of 2000 iterations: each restarts FIRE (v = 0, alpha = alpha0), which bounds
        // the inertial drift FIRE builds up under a moving (servo) energy landscape.
        const long chunk = std::min(spec.maxIterations - relax.iterations(), 2000L);
        m = relax.minimise(target, spec.forceRatio, kServoGain, kMaxGrowthRate, chunk);
        if (std::abs(m.pressure - target) < 0.1 * target && m.ratio < spec.forceRatio) {
            done = true;
            break;
        }
    }
    stats.converged = done;
    stats.finalForceRatio = m.ratio;
    const Eigen::Matrix3d stress = relax.stressTensor();
    stats.stressIsotropy = isotropy(stress);
    double jammedSolid = 0.0;
    for (double ri : relax.radii()) jammedSolid += 4.0 / 3.0 * kPi * ri * ri * ri;
    stats.jammedPorosity = 1.0 - jammedSolid / volume;

    // 3. Unload: one common shrink factor (1 - s). A pair overlap d becomes
    //    d - s (r1 + r2) and its bound b min(r1, r2) (1 - s), so s >= (d - b rmin) /
    //    (r1 + r2 - b rmin) for every pair, and s >= (d_w - b r) / (r (1 - b)) for every boundary
    //    contact. The smallest such s leaves the worst contact exactly at the bound and the rest
    //    as small gaps; an unloaded packing needs no further relaxation.
    const double b = spec.maxOverlapFraction * (1.0 - 1e-9);
    for (int pass = 0; pass < 5; ++pass) {
        const double s = relax.unloadShrink(b);
        if (s <= 0.0) break;
        relax.scaleRadii(1.0 - s);
    }
    m = relax.computeForces();

    // 4. Result and statistics.
    PackingResult out;
    out.positions = relax.positions();
    out.radii = relax.radii();
    stats.count = out.radii.size();
    stats.domainVolume = volume;
    double sumR = 0.0, sumV = 0.0;
    stats.minRadius = out.radii.front();
    stats.maxRadius = out.radii.front();
    for (double ri : out.radii) {
        sumR += ri;
        sumV += 4.0 / 3.0 * kPi * ri * ri * ri;
        stats.minRadius = std::min(stats.minRadius, ri);
        stats.maxRadius = std::max(stats.maxRadius, ri);
    }
    stats.meanRadius = sumR / n;
    stats.porosity = 1.0 - sumV / volume;
    stats.radiusScale = nominalScale * relax.scale();
    stats.maxOverlapFraction = m.maxPairRel;
    stats.maxWallOverlapFraction = m.maxWallRel;
    stats.meanOverlapFraction =
        m.contacts > 0 ? m.sumPairRel / static_cast<double>(m.contacts) : 0.0;
    stats.gapTolerance = spec.contactGapFraction * stats.minRadius;
    const auto pairs = nearPairs(out.positions, out.radii, stats.gapTolerance);
    stats.contactPairs = pairs.size();
    stats.meanCoordination = 2.0 * static_cast<double>(pairs.size()) / n;
    std::vector<int> z(out.radii.size(), 0);
    Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();
    for (const auto& [i, j] : pairs) {
        ++z[i];
        ++z[j];
        const Vec3 nij = (out.positions[j] - out.positions[i]).normalized();
        fabric += nij * nij.transpose();
    }
    stats.rattlerFraction =
        static_cast<double>(std::count_if(z.begin(), z.end(), [](int c) { return c < 3; })) / n;
    stats.fabricIsotropy = isotropy(fabric);
    stats.iterations = relax.iterations();
    stats.neighbourRebuilds = relax.rebuilds();
    {
        std::ostringstream os;
        os << (done ? "jammed state converged" : "iteration budget exhausted before convergence")
           << " (force ratio " << stats.finalForceRatio << ", " << stats.iterations
           << " FIRE iterations)";
        stats.message = os.str();
    }
    stats.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.stats = stats;
    return out;
}

ParticleIndex loadPacking(const PackingResult& packing, ParticleStore& store, double density) {
    checkPositive("packing.density", density);
    if (packing.positions.size() != packing.radii.size())
        reject("packing.radii", "must have one radius per position",
               static_cast<double>(packing.radii.size()));
    const auto first = static_cast<ParticleIndex>(store.size());
    for (std::size_t i = 0; i < packing.positions.size(); ++i)
        store.add(packing.positions[i], packing.radii[i], density);
    return first;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> nearPairs(const std::vector<Vec3>& positions,
                                                               const std::vector<double>& radii,
                                                               double gapTolerance) {
    if (!(gapTolerance >= 0.0) || !std::isfinite(gapTolerance))
        reject("packing.gapTolerance", "must be >= 0", gapTolerance);
    if (positions.size() != radii.size())
        reject("packing.radii", "must have one radius per position",
               static_cast<double>(radii.size()));
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    if (positions.size() < 2) return out;
    double rMax = 0.0;
    for (double r : radii) rMax = std::max(rMax, r);
    NeighbourGrid grid;
    grid.build(positions, 2.0 * rMax + gapTolerance);
    grid.forEachCandidatePair([&](std::uint32_t i, std::uint32_t j) {
        const double reach = radii[i] + radii[j] + gapTolerance;
        if ((positions[j] - positions[i]).squaredNorm() <= reach * reach)
            out.emplace_back(std::min(i, j), std::max(i, j));
    });
    std::sort(out.begin(), out.end());
    return out;
}

std::uint64_t packingHash(const PackingResult& packing) {
    std::uint64_t h = 1469598103934665603ull;
    const auto mix = [&](double v) {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        for (int k = 0; k < 8; ++k) {
            h ^= (bits >> (8 * k)) & 0xffu;
            h *= 1099511628211ull;
        }
    };
    for (const Vec3& p : packing.positions)
        for (int k = 0; k < 3; ++k) mix(p[k]);
    for (double r : packing.radii) mix(r);
    return h;
}

// ---------------------------------------------------------------------------------------------
// Paper geometries

PackingSpec paperHalfGrainSpec(std::uint64_t seed) {
    PackingSpec s;
    HemisphereDomain h;
    h.centre = Vec3::Zero();
    h.radius = 0.4e-3;  // m, Table 2
    h.domeUp = false;   // the contact with the bottom plate is at the pole z = -R
    s.domain = h;
    // Section 3: ~6 um near the contact, ~16 um in the middle of the grain. Quadratic grading
    // in the distance from the pole reaches 16 um at the flat-face centre (d = R); with it the
    // paper's 13,080 particles fill the half-grain at porosity ~0.40 with radius scale ~1.
    s.radius = RadiusField::radial(hemispherePole(h), 6e-6, 16e-6, 0.4e-3, 2.0, 0.15);
    s.count = 13080;
    s.porosity = 0.40;
    s.seed = seed;
    return s;
}

PackingSpec paperContactDiskSpec(std::uint64_t seed, bool paperCount) {
    PackingSpec s;
    CylinderDomain c;
    c.centre = Vec3::Zero();
    c.radius = 25e-6;  // m: 50 um nominal contact diameter at 2.4 N (section 4.2)
    c.height = 6e-6;   // m: disk thickness before carving (section 4.3)
    s.domain = c;
    s.radius = RadiusField::uniform(0.36e-6, 0.25);  // m, section 4.3 "average radius"
    s.count = paperCount ? 20583 : 0;                // section 4.3, test E before carving
    s.porosity = 0.38;
    s.seed = seed;
    return s;
}

}  // namespace agedem::engine
