#include <agedem/engine/NeighbourGrid.hpp>
#include <agedem/engine/Simulation.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace agedem::engine {

namespace {

constexpr std::size_t kParallelThreshold = 4096;  // below this, loops run on one thread

/// Keeps a vector in the plane normal to n, preserving its length (small-rotation update of a
/// history vector when the contact plane rotates, as in PFC's incremental shear update).
inline Vec3 rotateIntoPlane(const Vec3& v, const Vec3& n) {
    const double len2 = v.squaredNorm();
    if (len2 == 0.0) return v;
    Vec3 p = v - n * n.dot(v);
    const double p2 = p.squaredNorm();
    if (p2 == 0.0) return Vec3::Zero();
    return p * std::sqrt(len2 / p2);
}

/// Geometry of a bond between centres xi and xj: the contact point is mid-way across the gap
/// between the two surfaces, on the axis (shared by the force and the deformation passes).
struct BondFrame {
    Vec3 d;       // xj - xi, m
    double dist;  // |d|, m
    Vec3 nrm;     // unit axis i -> j
    Vec3 armI;    // centre of i -> contact point, m
    Vec3 armJ;    // centre of j -> contact point, m
};
inline BondFrame bondFrame(const Vec3& xi, const Vec3& xj, double ri, double rj) {
    BondFrame f;
    f.d = xj - xi;
    f.dist = f.d.norm();
    f.nrm = f.d / f.dist;
    const double ci = ri + 0.5 * (f.dist - ri - rj);
    f.armI = ci * f.nrm;
    f.armJ = f.armI - f.d;
    return f;
}

/// Geometry of a particle-particle contact: overlap > 0 when touching; the contact point is
/// in the middle of the overlap. The frame vectors are only set when touching.
struct ContactFrame {
    double overlap;  // m (<= 0: not touching)
    Vec3 d, nrm, armI, armJ;
};
inline ContactFrame contactFrame(const Vec3& xi, const Vec3& xj, double ri, double rj) {
    ContactFrame f;
    f.d = xj - xi;
    const double dist = f.d.norm();
    f.overlap = ri + rj - dist;
    if (f.overlap <= 0.0) return f;
    f.nrm = f.d / dist;
    f.armI = (ri - 0.5 * f.overlap) * f.nrm;
    f.armJ = f.armI - f.d;
    return f;
}

/// CSR incidence list: for every particle, the interactions it takes part in, with a flag
/// telling whether it is the second (j) partner. Gathering through it is what makes the
/// per-particle force sums independent of the thread count.
struct Incidence {
    std::vector<std::uint32_t> start;    // size n + 1
    std::vector<std::uint32_t> entries;  // (interaction << 1) | isJ

    template <class GetI, class GetJ>
    void build(std::size_t nParticles, std::size_t nItems, GetI gi, GetJ gj) {
        start.assign(nParticles + 1, 0);
        for (std::size_t k = 0; k < nItems; ++k) {
            ++start[gi(k) + 1];
            ++start[gj(k) + 1];
        }
        for (std::size_t p = 0; p < nParticles; ++p) start[p + 1] += start[p];
        entries.resize(start[nParticles]);
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < nItems; ++k) {
            entries[fill[gi(k)]++] = static_cast<std::uint32_t>(k << 1);
            entries[fill[gj(k)]++] = static_cast<std::uint32_t>((k << 1) | 1u);
        }
    }
};

inline void hashBytes(std::uint64_t& h, const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
        h ^= p[k];
        h *= 1099511628211ull;  // FNV-1a
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
struct Simulation::Impl {
    bool setUp = false;
    double dt = 1.0;
    int threads = 1;

    // Bonds (allocated only when the simulation has a bond store).
    std::vector<BondIndex> activeBonds;
    bool activeBondsDirty = true;
    std::vector<Vec3> bondForceJ, bondTorqueI, bondTorqueJ;  // per bond slot
    std::vector<std::uint8_t> bondFail;                      // 0 ok, 1 tension, 2 shear
    Incidence bondIncidence;
    std::size_t bondIncidenceSize = 0;

    // Particle-particle contacts (only when enabled).
    std::optional<ContactMaterial> contactMaterial;
    std::vector<ParticleIndex> pairI, pairJ;  // candidate pairs, sorted by (i, j)
    std::vector<Vec3> pairShear;              // shear force on j, N (history)
    std::vector<Vec3> pairForceJ, pairTorqueI, pairTorqueJ;
    std::vector<double> pairNormal;  // normal force, N (0 = not touching)
    Incidence pairIncidence;
    std::vector<Vec3> refPosition;  // positions at the last list build
    double skin = 0.0;

    // Walls.
    struct WallData {
        Wall wall;
        ContactMaterial material;
        Vec3 refPoint = Vec3::Zero();     // position at the last neighbour build
        std::vector<Vec3> shear;          // per particle shear force, N (history)
        std::vector<double> normalForce;  // per particle normal force, N
        double force = 0.0;               // summed normal force, N
        double stiffness = 0.0;           // summed kn of touching contacts, N/m
        double reachStiffness = 0.0;      // summed kn of particles within reach, N/m
    };
    std::vector<WallData> walls;

    std::optional<ServoSettings> servo;
    Vec3 gravity = Vec3::Zero();
    bool hasGravity = false;
    struct AppliedLoad {
        ParticleIndex p;
        Vec3 force, torque;
    };
    std::vector<AppliedLoad> loads;

    // Integration.
    std::vector<double> invMass, invInertia;  // scaled (or physical) inverses; 0 = fixed
    std::vector<double> unbalanced;           // |F| per particle at the last evaluation
    bool forcesCurrent = false;
};

Simulation::Simulation() : m_impl(std::make_unique<Impl>()) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

Simulation::Simulation(const Simulation& other)
    : m_particles(other.m_particles),
      m_bonds(other.m_bonds ? std::make_unique<BondStore>(*other.m_bonds) : nullptr),
      m_impl(std::make_unique<Impl>(*other.m_impl)),
      m_integrator(other.m_integrator),
      m_failures(other.m_failures),
      m_time(other.m_time),
      m_bondEvaluations(other.m_bondEvaluations),
      m_cycles(other.m_cycles) {}

Simulation Simulation::clone() const {
    return Simulation(*this);
}

// ---- set-up ---------------------------------------------------------------------------------

BondStore& Simulation::enableBonds() {
    if (!m_bonds) m_bonds = std::make_unique<BondStore>();
    m_impl->setUp = false;
    return *m_bonds;
}

BondIndex Simulation::addBond(ParticleIndex i, ParticleIndex j, const BondMaterial& material,
                              double sigmaC, double tauC) {
    const std::size_t n = m_particles.size();
    if (i >= n || j >= n) {
        std::ostringstream os;
        os << "bond.particles: particle index " << (i >= n ? i : j) << " does not exist (" << n
           << " particles)";
        throw ParameterError(os.str());
    }
    requirePositive("bond.youngsModulus", material.youngsModulus);
    requirePositive("bond.stiffnessRatio", material.stiffnessRatio);
    requirePositive("bond.radiusMultiplier", material.radiusMultiplier);
    const double ri = m_particles.radius()[i], rj = m_particles.radius()[j];
    const double rest = (m_particles.position()[j] - m_particles.position()[i]).norm();
    const double knBar = material.youngsModulus / (ri + rj);  // PFC5: kn_bar = E_bar / L
    const double ksBar = knBar / material.stiffnessRatio;
    BondStore& store = enableBonds();
    const BondIndex b = store.add(i, j, rest, material.radiusMultiplier * std::min(ri, rj), knBar,
                                  ksBar, sigmaC, tauC);
    store.normal[b] = (m_particles.position()[j] - m_particles.position()[i]) / rest;
    return b;
}

std::size_t Simulation::bondNeighbours(const BondMaterial& material, double gapTolerance,
                                       const StrengthDistribution& strengths) {
    requireNonNegative("bond.gapTolerance", gapTolerance);
    requirePositive("bond.strength.tensileMean", strengths.tensileMean);
    requirePositive("bond.strength.shearMean", strengths.shearMean);
    requireNonNegative("bond.strength.tensileStdDev", strengths.tensileStdDev);
    requireNonNegative("bond.strength.shearStdDev", strengths.shearStdDev);
    if (!(strengths.minFraction > 0.0 && strengths.minFraction < 1.0))
        throw ParameterError("bond.strength.minFraction: must be in (0, 1)");
    const auto& pos = m_particles.position();
    const auto& rad = m_particles.radius();
    if (pos.empty()) return 0;
    const double rmax = *std::max_element(rad.begin(), rad.end());
    NeighbourGrid grid;
    grid.build(pos, 2.0 * rmax + gapTolerance);
    std::vector<std::pair<ParticleIndex, ParticleIndex>> pairs;
    grid.forEachCandidatePair([&](std::uint32_t i, std::uint32_t j) {
        const double gap = (pos[j] - pos[i]).norm() - rad[i] - rad[j];
        if (gap <= gapTolerance) pairs.emplace_back(i, j);
    });
    std::sort(pairs.begin(), pairs.end());
    PortableRng rng(strengths.seed);
    auto draw = [&](double mean, double sd) {
        for (;;) {
            const double v = mean + sd * rng.normal();
            if (v >= strengths.minFraction * mean) return v;
        }
    };
    for (const auto& [i, j] : pairs) {
        const double sc = draw(strengths.tensileMean, strengths.tensileStdDev);
        const double tc = draw(strengths.shearMean, strengths.shearStdDev);
        addBond(i, j, material, sc, tc);
    }
    return pairs.size();
}

void Simulation::enableContacts(const ContactMaterial& material) {
    requirePositive("contact.youngsModulus", material.youngsModulus);
    requirePositive("contact.stiffnessRatio", material.stiffnessRatio);
    requireNonNegative("contact.friction", material.friction);
    m_impl->contactMaterial = material;
    m_impl->setUp = false;
}
bool Simulation::hasContacts() const {
    return m_impl->contactMaterial.has_value();
}

std::size_t Simulation::addWall(const Wall& wall, const ContactMaterial& material) {
    requirePositive("wall.youngsModulus", material.youngsModulus);
    requirePositive("wall.stiffnessRatio", material.stiffnessRatio);
    requireNonNegative("wall.friction", material.friction);
    const double nn = wall.normal.norm();
    if (!(nn > 0.0) || !std::isfinite(nn)) throw ParameterError("wall.normal: must be non-zero");
    Impl::WallData w;
    w.wall = wall;
    w.wall.normal /= nn;
    w.material = material;
    m_impl->walls.push_back(std::move(w));
    m_impl->setUp = false;
    return m_impl->walls.size() - 1;
}
std::size_t Simulation::wallCount() const {
    return m_impl->walls.size();
}
Wall& Simulation::wall(std::size_t w) {
    return m_impl->walls.at(w).wall;
}
const Wall& Simulation::wall(std::size_t w) const {
    return m_impl->walls.at(w).wall;
}
double Simulation::wallForce(std::size_t w) const {
    return m_impl->walls.at(w).force;
}

void Simulation::enableServo(const ServoSettings& s) {
    if (s.wall >= m_impl->walls.size())
        throw ParameterError("servo.wall: wall " + std::to_string(s.wall) + " does not exist");
    requirePositive("servo.targetForce", s.targetForce);
    if (!(s.gainFactor > 0.0 && s.gainFactor <= 1.0))
        throw ParameterError("servo.gainFactor: must be in (0, 1], got " +
                             std::to_string(s.gainFactor));
    requirePositive("servo.maxSpeed", s.maxSpeed);
    requirePositive("servo.tolerance", s.tolerance);
    m_impl->servo = s;
}
bool Simulation::hasServo() const {
    return m_impl->servo.has_value();
}
const ServoSettings& Simulation::servo() const {
    return m_impl->servo.value();
}
void Simulation::setServoTarget(double f) {
    requirePositive("servo.targetForce", f);
    m_impl->servo.value().targetForce = f;
}
double Simulation::servoError() const {
    if (!m_impl->servo) return 0.0;
    const auto& s = *m_impl->servo;
    return std::abs(m_impl->walls[s.wall].force - s.targetForce) / s.targetForce;
}

void Simulation::setGravity(const Vec3& g) {
    for (int d = 0; d < 3; ++d) requireFinite("gravity", g[d]);
    m_impl->gravity = g;
    m_impl->hasGravity = g.squaredNorm() > 0.0;
}

void Simulation::applyLoad(ParticleIndex p, const Vec3& force, const Vec3& torque) {
    if (p >= m_particles.size())
        throw ParameterError("load.particle: particle index " + std::to_string(p) +
                             " does not exist");
    for (int d = 0; d < 3; ++d) {
        requireFinite("load.force", force[d]);
        requireFinite("load.torque", torque[d]);
    }
    m_impl->loads.push_back({p, force, torque});
}

void Simulation::setIntegrator(const IntegratorSettings& s) {
    requireNonNegative("integrator.dt", s.dt);
    if (!(s.localDamping >= 0.0 && s.localDamping < 1.0))
        throw ParameterError("integrator.localDamping: must be in [0, 1), got " +
                             std::to_string(s.localDamping));
    requirePositive("integrator.massSafety", s.massSafety);
    requirePositive("integrator.skinFraction", s.skinFraction);
    if (s.threads < 0) throw ParameterError("integrator.threads: must be >= 0");
    m_integrator = s;
    m_impl->setUp = false;
}

// ---- internal helpers -----------------------------------------------------------------------

namespace {

struct Kernels {
    // Contact stiffness (PFC5 linear): kn = E pi min(R)^2 / (R1 + R2).
    static double pairKn(const ContactMaterial& m, double ri, double rj) {
        const double rmin = std::min(ri, rj);
        return m.youngsModulus * std::numbers::pi * rmin * rmin / (ri + rj);
    }
    // Ball-wall: A = pi R^2, L = R -> kn = E pi R.
    static double wallKn(const ContactMaterial& m, double r) {
        return m.youngsModulus * std::numbers::pi * r;
    }
};

}  // namespace

/// Builds (or rebuilds) the contact candidate list, carrying shear history over by a merge of
/// the old and new sorted pair lists, and refreshes the scaled inertias.
static void rebuildNeighbours(Simulation::Impl& im, const ParticleStore& ps);
static void refreshInertia(Simulation::Impl& im, const ParticleStore& ps, const BondStore* bonds,
                           const IntegratorSettings& is);

/// Rebuilds the compact list of active bond slots after bonds broke (both force and
/// deformation passes loop over it).
static void refreshActiveBonds(Simulation::Impl& im, const BondStore& bs) {
    if (!im.activeBondsDirty) return;
    im.activeBonds.clear();
    for (std::size_t b = 0; b < bs.size(); ++b)
        if (bs.isActive(static_cast<BondIndex>(b)))
            im.activeBonds.push_back(static_cast<BondIndex>(b));
    im.activeBondsDirty = false;
}

void rebuildNeighbours(Simulation::Impl& im, const ParticleStore& ps) {
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    im.refPosition = pos;
    for (auto& w : im.walls) w.refPoint = w.wall.point;
    if (!im.contactMaterial || pos.empty()) return;
    const double rmax = *std::max_element(rad.begin(), rad.end());
    NeighbourGrid grid;
    grid.build(pos, 2.0 * rmax + im.skin);
    std::vector<std::pair<ParticleIndex, ParticleIndex>> pairs;
    pairs.reserve(pos.size() * 8);
    grid.forEachCandidatePair([&](std::uint32_t i, std::uint32_t j) {
        const double cut = rad[i] + rad[j] + im.skin;
        if ((pos[j] - pos[i]).squaredNorm() < cut * cut) pairs.emplace_back(i, j);
    });
    std::sort(pairs.begin(), pairs.end());
    std::vector<ParticleIndex> ni(pairs.size()), nj(pairs.size());
    std::vector<Vec3> nshear(pairs.size(), Vec3::Zero());
    std::size_t o = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        ni[k] = pairs[k].first;
        nj[k] = pairs[k].second;
        while (o < im.pairI.size() && std::make_pair(im.pairI[o], im.pairJ[o]) < pairs[k]) ++o;
        if (o < im.pairI.size() && im.pairI[o] == ni[k] && im.pairJ[o] == nj[k])
            nshear[k] = im.pairShear[o];
    }
    im.pairI = std::move(ni);
    im.pairJ = std::move(nj);
    im.pairShear = std::move(nshear);
    const std::size_t m = im.pairI.size();
    im.pairForceJ.assign(m, Vec3::Zero());
    im.pairTorqueI.assign(m, Vec3::Zero());
    im.pairTorqueJ.assign(m, Vec3::Zero());
    im.pairNormal.assign(m, 0.0);
    im.pairIncidence.build(
        pos.size(), m, [&](std::size_t k) { return im.pairI[k]; },
        [&](std::size_t k) { return im.pairJ[k]; });
}

void refreshInertia(Simulation::Impl& im, const ParticleStore& ps, const BondStore* bonds,
                    const IntegratorSettings& is) {
    const std::size_t n = ps.size();
    im.invMass.assign(n, 0.0);
    im.invInertia.assign(n, 0.0);
    if (!is.densityScaling) {
        for (std::size_t p = 0; p < n; ++p) {
            if (ps.fixed()[p]) continue;
            im.invMass[p] = 1.0 / ps.mass()[p];
            im.invInertia[p] = 1.0 / ps.inertia()[p];
        }
        return;
    }
    // Density scaling: m_p = s k_p dt^2 with k_p the summed (Gershgorin row-sum) stiffness of
    // everything that can act on p before the next rebuild (PFC manual, "density scaling").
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
    if (im.contactMaterial) {
        const auto& m = *im.contactMaterial;
        for (std::size_t k = 0; k < im.pairI.size(); ++k) {
            const ParticleIndex i = im.pairI[k], j = im.pairJ[k];
            const double kn = Kernels::pairKn(m, rad[i], rad[j]);
            const double ks = kn / m.stiffnessRatio;
            for (const ParticleIndex p : {i, j}) {
                ktr[p] += kn + ks;
                krot[p] += ks * rad[p] * rad[p];
            }
        }
    }
    for (auto& w : im.walls) {
        const double reach = 2.0 * im.skin;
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
    const double dt2 = im.dt * im.dt;
    for (std::size_t p = 0; p < n; ++p) {
        if (ps.fixed()[p]) continue;
        // An isolated particle keeps its physical inertia (it only matters under gravity).
        const double m = ktr[p] > 0.0 ? is.massSafety * ktr[p] * dt2 : ps.mass()[p];
        const double i = krot[p] > 0.0 ? is.massSafety * krot[p] * dt2 : ps.inertia()[p];
        im.invMass[p] = 1.0 / m;
        im.invInertia[p] = 1.0 / i;
    }
}

void Simulation::setup() {
    Impl& im = *m_impl;
    const std::size_t n = m_particles.size();
    if (n == 0) throw ParameterError("particles: the simulation has no particles");
    double rsum = 0.0;
    for (double r : m_particles.radius()) rsum += r;
    im.skin = m_integrator.skinFraction * rsum / static_cast<double>(n);
#ifdef _OPENMP
    im.threads = m_integrator.threads > 0 ? m_integrator.threads : omp_get_max_threads();
#else
    im.threads = 1;
#endif
    if (m_integrator.dt > 0.0) {
        im.dt = m_integrator.dt;
    } else if (m_integrator.densityScaling) {
        im.dt = 1.0;
    } else {
        // 0.2 x the smallest sqrt(m / k) over particles, from the summed stiffness.
        IntegratorSettings probe = m_integrator;
        probe.densityScaling = true;
        im.dt = 1.0;
        im.pairI.clear();
        im.pairJ.clear();
        im.pairShear.clear();
        rebuildNeighbours(im, m_particles);
        refreshInertia(im, m_particles, m_bonds.get(), probe);
        double dtMin = std::numeric_limits<double>::infinity();
        for (std::size_t p = 0; p < n; ++p) {
            if (m_particles.fixed()[p] || im.invMass[p] == 0.0) continue;
            const double k = 1.0 / (im.invMass[p] * probe.massSafety);  // k dt^2 with dt = 1
            dtMin = std::min(dtMin, std::sqrt(m_particles.mass()[p] / k));
            const double kr = 1.0 / (im.invInertia[p] * probe.massSafety);
            dtMin = std::min(dtMin, std::sqrt(m_particles.inertia()[p] / kr));
        }
        im.dt = std::isfinite(dtMin) ? 0.2 * dtMin : 1e-6;
    }
    if (m_bonds) {
        const std::size_t nb = m_bonds->size();
        for (std::size_t b = 0; b < nb; ++b)
            if (m_bonds->i[b] >= n || m_bonds->j[b] >= n)
                throw ParameterError("bond.particles: bond " + std::to_string(b) +
                                     " refers to an absent particle");
        im.bondForceJ.assign(nb, Vec3::Zero());
        im.bondTorqueI.assign(nb, Vec3::Zero());
        im.bondTorqueJ.assign(nb, Vec3::Zero());
        im.bondFail.assign(nb, 0);
        im.bondIncidence.build(
            n, nb, [&](std::size_t b) { return m_bonds->i[b]; },
            [&](std::size_t b) { return m_bonds->j[b]; });
        im.bondIncidenceSize = nb;
        im.activeBondsDirty = true;
    }
    for (auto& w : im.walls) {
        w.shear.assign(n, Vec3::Zero());
        w.normalForce.assign(n, 0.0);
    }
    im.pairI.clear();
    im.pairJ.clear();
    im.pairShear.clear();
    rebuildNeighbours(im, m_particles);
    refreshInertia(im, m_particles, m_bonds.get(), m_integrator);
    im.unbalanced.assign(n, 0.0);
    im.setUp = true;
    im.forcesCurrent = false;
    spdlog::debug("engine: setup {} particles, {} bonds, {} candidate pairs, {} walls, dt {:.3g}",
                  n, m_bonds ? m_bonds->activeCount() : 0, im.pairI.size(), im.walls.size(), im.dt);
}

// ---- forces ---------------------------------------------------------------------------------

void Simulation::computeForces() {
    if (!m_impl->setUp) setup();
    Impl& im = *m_impl;
    const std::size_t n = m_particles.size();
    const auto& pos = m_particles.position();
    const auto& rad = m_particles.radius();
    const int nt = im.threads;

    // Bonds (P&C 2004): forces from the stored total deformation and the current radius.
    if (m_bonds) {
        BondStore& bs = *m_bonds;
        refreshActiveBonds(im, bs);
        const std::size_t na = im.activeBonds.size();
        std::size_t failing = 0;
#pragma omp parallel for schedule(static) num_threads(nt) if (na > kParallelThreshold) \
    reduction(+ : failing)
        for (std::size_t k = 0; k < na; ++k) {
            const BondIndex b = im.activeBonds[k];
            const ParticleIndex i = bs.i[b], j = bs.j[b];
            const BondFrame fr = bondFrame(pos[i], pos[j], rad[i], rad[j]);
            const Vec3& nrm = fr.nrm;
            const double rb = bs.radius[b];
            const auto sec = pbond::section(rb);
            const double kn = bs.knBar[b], ks = bs.ksBar[b];
            const double un = fr.dist - bs.restLength[b];
            const Vec3& us = bs.shear[b];
            const double tw = bs.twist[b];
            const Vec3& bd = bs.bend[b];
            // Stresses at the bond rim (P&C 2004 eq. 11-12).
            const double sigma = kn * (un + bd.norm() * rb);
            const double tau = ks * (us.norm() + std::abs(tw) * rb);
            if (sigma >= bs.sigmaC[b] || tau >= bs.tauC[b]) {
                im.bondFail[b] = sigma >= bs.sigmaC[b] ? 1 : 2;
                im.bondForceJ[b].setZero();
                im.bondTorqueI[b].setZero();
                im.bondTorqueJ[b].setZero();
                ++failing;
                continue;
            }
            // Force on j: axial restoring force plus shear resisting j's displacement.
            const Vec3 fj = -(kn * sec.area * un) * nrm - (ks * sec.area) * us;
            // Moments on j: twist about n and bending, resisting j's rotation relative to i.
            const Vec3 mj = -(ks * sec.polar * tw) * nrm - (kn * sec.inertia) * bd;
            im.bondForceJ[b] = fj;
            im.bondTorqueI[b] = fr.armI.cross(-fj) - mj;
            im.bondTorqueJ[b] = fr.armJ.cross(fj) + mj;
        }
        m_bondEvaluations += na;
        if (failing > 0) {
            for (std::size_t k = 0; k < na; ++k) {
                const BondIndex b = im.activeBonds[k];
                if (!im.bondFail[b]) continue;
                recordFailure(b, im.bondFail[b] == 1 ? FailureCause::Tension : FailureCause::Shear);
                bs.markBroken(b);
                im.bondFail[b] = 0;
            }
            im.activeBondsDirty = true;
        }
    }

    // Particle-particle contacts (PFC5 linear): normal from the overlap, shear from history.
    if (im.contactMaterial) {
        const ContactMaterial& cm = *im.contactMaterial;
        const std::size_t m = im.pairI.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (m > kParallelThreshold)
        for (std::size_t k = 0; k < m; ++k) {
            const ParticleIndex i = im.pairI[k], j = im.pairJ[k];
            const ContactFrame fr = contactFrame(pos[i], pos[j], rad[i], rad[j]);
            if (fr.overlap <= 0.0) {
                im.pairNormal[k] = 0.0;
                im.pairForceJ[k].setZero();
                im.pairTorqueI[k].setZero();
                im.pairTorqueJ[k].setZero();
                continue;
            }
            const double fn = Kernels::pairKn(cm, rad[i], rad[j]) * fr.overlap;
            const Vec3 fj = fn * fr.nrm + im.pairShear[k];
            im.pairNormal[k] = fn;
            im.pairForceJ[k] = fj;
            im.pairTorqueI[k] = fr.armI.cross(-fj);
            im.pairTorqueJ[k] = fr.armJ.cross(fj);
        }
    }

    // Gather per particle in a fixed order (thread-count independent), plus walls and body
    // forces.
    auto& force = m_particles.force();
    auto& torque = m_particles.torque();
    const bool hasBonds = m_bonds != nullptr;
    const bool hasPairs = im.contactMaterial.has_value();
    const std::size_t nw = im.walls.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) {
        Vec3 f = Vec3::Zero(), t = Vec3::Zero();
        if (hasBonds) {
            for (std::uint32_t e = im.bondIncidence.start[p]; e < im.bondIncidence.start[p + 1];
                 ++e) {
                const std::uint32_t code = im.bondIncidence.entries[e];
                const std::uint32_t b = code >> 1;
                if (code & 1u) {
                    f += im.bondForceJ[b];
                    t += im.bondTorqueJ[b];
                } else {
                    f -= im.bondForceJ[b];
                    t += im.bondTorqueI[b];
                }
            }
        }
        if (hasPairs) {
            for (std::uint32_t e = im.pairIncidence.start[p]; e < im.pairIncidence.start[p + 1];
                 ++e) {
                const std::uint32_t code = im.pairIncidence.entries[e];
                const std::uint32_t k = code >> 1;
                if (im.pairNormal[k] == 0.0) continue;
                if (code & 1u) {
                    f += im.pairForceJ[k];
                    t += im.pairTorqueJ[k];
                } else {
                    f -= im.pairForceJ[k];
                    t += im.pairTorqueI[k];
                }
            }
        }
        for (std::size_t w = 0; w < nw; ++w) {
            Impl::WallData& wd = im.walls[w];
            const double overlap = rad[p] - (pos[p] - wd.wall.point).dot(wd.wall.normal);
            if (overlap <= 0.0) {
                wd.normalForce[p] = 0.0;
                continue;
            }
            const double fn = Kernels::wallKn(wd.material, rad[p]) * overlap;
            const Vec3 fw = fn * wd.wall.normal + wd.shear[p];
            wd.normalForce[p] = fn;
            f += fw;
            t += (-rad[p] * wd.wall.normal).cross(fw);
        }
        if (im.hasGravity) f += m_particles.mass()[p] * im.gravity;
        force[p] = f;
        torque[p] = t;
    }
    for (const auto& l : im.loads) {
        force[l.p] += l.force;
        torque[l.p] += l.torque;
    }
    for (auto& wd : im.walls) {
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
    // Unbalanced load per particle: force plus torque over the radius (a force-equivalent), so
    // that a pure moment load is not mistaken for equilibrium.
    for (std::size_t p = 0; p < n; ++p)
        im.unbalanced[p] =
            m_particles.fixed()[p] ? 0.0 : force[p].norm() + torque[p].norm() / rad[p];
    im.forcesCurrent = true;
}

// ---- motion ---------------------------------------------------------------------------------

void Simulation::cycle() {
    if (!m_impl->setUp) setup();
    Impl& im = *m_impl;
    if (!im.forcesCurrent) computeForces();
    const std::size_t n = m_particles.size();
    const double dt = im.dt;
    const double alpha = m_integrator.localDamping;
    auto& pos = m_particles.position();
    auto& vel = m_particles.velocity();
    auto& omg = m_particles.angularVelocity();
    const auto& force = m_particles.force();
    const auto& torque = m_particles.torque();
    const int nt = im.threads;

    // Servo: PFC wall servo, v = G (F_target - F_wall), G = alpha_s / (K_c dt), |v| <= vmax.
    if (im.servo) {
        const ServoSettings& s = *im.servo;
        Impl::WallData& wd = im.walls[s.wall];
        double v = s.maxSpeed;
        if (s.mode == ServoMode::Pfc) {
            if (wd.stiffness > 0.0) {
                const double gain = s.gainFactor / (wd.stiffness * dt);
                v = std::clamp(gain * (s.targetForce - wd.force), -s.maxSpeed, s.maxSpeed);
            }
        } else if (wd.stiffness > 0.0) {
            // Damped platen dynamics: F = F_target - F_wall along the normal, local damping,
            // scaled mass from the summed stiffness that can touch the wall (refreshInertia).
            const double f = s.targetForce - wd.force;
            const double vOld = wd.wall.velocity.dot(wd.wall.normal);
            double fd = f;
            if (vOld != 0.0) fd -= alpha * std::abs(f) * std::copysign(1.0, vOld);
            const double mass =
                m_integrator.massSafety * std::max(wd.stiffness, wd.reachStiffness) * dt * dt;
            v = std::clamp(vOld + fd / mass * dt, -s.maxSpeed, s.maxSpeed);
        }
        wd.wall.velocity = v * wd.wall.normal;
    }

    // Leapfrog (velocity Verlet) with Cundall local damping per degree of freedom:
    // F_d = -alpha |F| sign(v) (PFC manual, local damping).
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) {
        if (im.invMass[p] == 0.0) {  // fixed: moves kinematically with its prescribed velocity
            pos[p] += vel[p] * dt;
            continue;
        }
        Vec3 f = force[p], t = torque[p];
        if (alpha > 0.0) {
            for (int d = 0; d < 3; ++d) {
                if (vel[p][d] != 0.0)
                    f[d] -= alpha * std::abs(f[d]) * std::copysign(1.0, vel[p][d]);
                if (omg[p][d] != 0.0)
                    t[d] -= alpha * std::abs(t[d]) * std::copysign(1.0, omg[p][d]);
            }
        }
        vel[p] += f * (im.invMass[p] * dt);
        omg[p] += t * (im.invInertia[p] * dt);
        pos[p] += vel[p] * dt;
    }
    for (auto& wd : im.walls) wd.wall.point += wd.wall.velocity * dt;

    // Deformation increments from the motion just made (P&C 2004 incremental shear, twist and
    // bending; contact shear with Coulomb slip).
    const auto& rad = m_particles.radius();
    if (m_bonds) {
        BondStore& bs = *m_bonds;
        refreshActiveBonds(im, bs);
        const std::size_t na = im.activeBonds.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (na > kParallelThreshold)
        for (std::size_t k = 0; k < na; ++k) {
            const BondIndex b = im.activeBonds[k];
            const ParticleIndex i = bs.i[b], j = bs.j[b];
            const BondFrame fr = bondFrame(pos[i], pos[j], rad[i], rad[j]);
            const Vec3& nrm = fr.nrm;
            const Vec3 vrel = (vel[j] + omg[j].cross(fr.armJ)) - (vel[i] + omg[i].cross(fr.armI));
            const Vec3 du = vrel * dt;
            const Vec3 dus = du - nrm * nrm.dot(du);
            const Vec3 dth = (omg[j] - omg[i]) * dt;
            const double dtw = dth.dot(nrm);
            bs.shear[b] = rotateIntoPlane(bs.shear[b], nrm) + dus;
            bs.twist[b] += dtw;
            bs.bend[b] = rotateIntoPlane(bs.bend[b], nrm) + (dth - dtw * nrm);
            bs.normal[b] = nrm;
        }
    }
    if (im.contactMaterial) {
        const ContactMaterial& cm = *im.contactMaterial;
        const std::size_t m = im.pairI.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (m > kParallelThreshold)
        for (std::size_t k = 0; k < m; ++k) {
            const ParticleIndex i = im.pairI[k], j = im.pairJ[k];
            const ContactFrame fr = contactFrame(pos[i], pos[j], rad[i], rad[j]);
            if (fr.overlap <= 0.0) {
                im.pairShear[k].setZero();
                continue;
            }
            const Vec3& nrm = fr.nrm;
            const double overlap = fr.overlap;
            const Vec3 vrel = (vel[j] + omg[j].cross(fr.armJ)) - (vel[i] + omg[i].cross(fr.armI));
            const Vec3 du = vrel * dt;
            const double kn = Kernels::pairKn(cm, rad[i], rad[j]);
            const double ks = kn / cm.stiffnessRatio;
            Vec3 fs = rotateIntoPlane(im.pairShear[k], nrm) - ks * (du - nrm * nrm.dot(du));
            const double limit = cm.friction * kn * overlap;  // Coulomb: |Fs| <= mu Fn
            const double fsn = fs.norm();
            if (fsn > limit) fs *= limit / fsn;
            im.pairShear[k] = fs;
        }
    }
    for (auto& wd : im.walls) {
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
            const double limit = wd.material.friction * kn * overlap;
            const double fsn = fs.norm();
            if (fsn > limit) fs *= limit / fsn;
            wd.shear[p] = fs;
        }
    }

    // Verlet skin: rebuild when anything moved more than half the skin since the last build.
    if (im.contactMaterial || !im.walls.empty()) {
        double maxMove2 = 0.0;
        for (std::size_t p = 0; p < n; ++p)
            maxMove2 = std::max(maxMove2, (pos[p] - im.refPosition[p]).squaredNorm());
        for (const auto& wd : im.walls)
            maxMove2 = std::max(maxMove2, (wd.wall.point - wd.refPoint).squaredNorm());
        if (4.0 * maxMove2 > im.skin * im.skin) {
            rebuildNeighbours(im, m_particles);
            refreshInertia(im, m_particles, m_bonds.get(), m_integrator);
        }
    }
    ++m_cycles;
    computeForces();
}

Diagnostics Simulation::diagnostics() const {
    Diagnostics d;
    const Impl& im = *m_impl;
    const std::size_t n = m_particles.size();
    std::size_t free = 0;
    for (std::size_t p = 0; p < n; ++p) {
        if (m_particles.fixed()[p]) continue;
        ++free;
        const double u = im.unbalanced.empty() ? 0.0 : im.unbalanced[p];
        d.meanUnbalancedForce += u;
        d.maxUnbalancedForce = std::max(d.maxUnbalancedForce, u);
        if (!im.invMass.empty() && im.invMass[p] > 0.0) {
            d.kineticEnergy += 0.5 * m_particles.velocity()[p].squaredNorm() / im.invMass[p];
            d.kineticEnergy +=
                0.5 * m_particles.angularVelocity()[p].squaredNorm() / im.invInertia[p];
        }
    }
    if (free) d.meanUnbalancedForce /= static_cast<double>(free);
    std::size_t count = 0;
    double sum = 0.0;
    if (m_bonds) {
        for (const BondIndex b : im.activeBonds) {
            const double f = im.bondForceJ[b].norm();
            sum += f;
            d.maxInteractionForce = std::max(d.maxInteractionForce, f);
            ++count;
        }
    }
    for (std::size_t k = 0; k < im.pairNormal.size(); ++k) {
        if (im.pairNormal[k] <= 0.0) continue;
        const double f = im.pairForceJ[k].norm();
        sum += f;
        d.maxInteractionForce = std::max(d.maxInteractionForce, f);
        ++count;
        ++d.touchingContacts;
    }
    for (const auto& wd : im.walls) {
        for (std::size_t p = 0; p < wd.normalForce.size(); ++p) {
            if (wd.normalForce[p] <= 0.0) continue;
            const double f = wd.normalForce[p];
            sum += f;
            d.maxInteractionForce = std::max(d.maxInteractionForce, f);
            ++count;
            ++d.touchingContacts;
        }
    }
    for (const auto& l : im.loads) {
        sum += l.force.norm() + l.torque.norm() / m_particles.radius()[l.p];
        ++count;
    }
    if (count) d.meanInteractionForce = sum / static_cast<double>(count);
    return d;
}

RelaxResult Simulation::relax(const RelaxSettings& s) {
    requirePositive("relax.ratio", s.ratio);
    if (s.checkInterval <= 0) throw ParameterError("relax.checkInterval: must be > 0");
    if (s.maxCycles <= 0) throw ParameterError("relax.maxCycles: must be > 0");
    if (!m_impl->setUp) setup();
    if (!m_impl->forcesCurrent) computeForces();
    RelaxResult r;
    const std::size_t failuresBefore = m_failures.size();
    auto ratioNow = [&](double& ratio) {
        const Diagnostics d = diagnostics();
        const double num = s.kind == RatioKind::Mean ? d.meanUnbalancedForce : d.maxUnbalancedForce;
        if (!std::isfinite(num) || !std::isfinite(d.meanInteractionForce)) return false;
        ratio =
            d.meanInteractionForce > 0.0 ? num / d.meanInteractionForce : (num == 0.0 ? 0.0 : 1.0);
        return true;
    };
    long cycles = 0;
    for (;;) {
        double ratio = 0.0;
        if (!ratioNow(ratio)) {
            r.message = "numerical instability: non-finite forces after " + std::to_string(cycles) +
                        " cycles";
            r.cycles = cycles;
            break;
        }
        r.ratio = ratio;
        r.servoError = servoError();
        spdlog::trace("engine: relax check at {} cycles: ratio {:.3g}, servo error {:.3g}", cycles,
                      ratio, r.servoError);
        const bool servoOk = !m_impl->servo || r.servoError <= m_impl->servo->tolerance;
        if (cycles >= s.minCycles && ratio <= s.ratio && servoOk) {
            r.converged = true;
            r.cycles = cycles;
            r.message = "converged";
            break;
        }
        if (cycles >= s.maxCycles) {
            std::ostringstream os;
            os << "did not converge in " << cycles << " cycles: ratio " << ratio << " (target "
               << s.ratio << ")";
            if (m_impl->servo) os << ", servo error " << r.servoError;
            os << "; the system may be failing";
            r.message = os.str();
            r.cycles = cycles;
            break;
        }
        for (long c = 0; c < s.checkInterval; ++c) cycle();
        cycles += s.checkInterval;
    }
    r.failures = m_failures.size() - failuresBefore;
    spdlog::debug("engine: relax {} after {} cycles (ratio {:.3g}, servo {:.3g}, {} failures)",
                  r.converged ? "converged" : "FAILED", r.cycles, r.ratio, r.servoError,
                  r.failures);
    return r;
}

// ---- bond access for the clocks ----------------------------------------------------------------

void Simulation::breakBond(BondIndex b, FailureCause cause) {
    if (!m_bonds || b >= m_bonds->size())
        throw ParameterError("bond: index " + std::to_string(b) + " does not exist");
    BondStore& bs = *m_bonds;
    if (!bs.isActive(b)) return;
    recordFailure(b, cause);
    bs.markBroken(b);
    if (b < m_impl->bondForceJ.size()) {
        m_impl->bondForceJ[b].setZero();
        m_impl->bondTorqueI[b].setZero();
        m_impl->bondTorqueJ[b].setZero();
    }
    m_impl->activeBondsDirty = true;
    m_impl->forcesCurrent = false;
}

void Simulation::recordFailure(BondIndex b, FailureCause cause) {
    const BondStore& bs = *m_bonds;
    const auto st = bondStress(b);
    BondFailure f;
    f.bond = bs.id[b];
    f.particle1 = m_particles.id()[bs.i[b]];
    f.particle2 = m_particles.id()[bs.j[b]];
    f.time = m_time;
    f.cause = cause;
    f.sigma = st.sigma;
    f.tau = st.tau;
    f.radius = bs.radius[b];
    f.position = 0.5 * (m_particles.position()[bs.i[b]] + m_particles.position()[bs.j[b]]);
    m_failures.push_back(f);
}

void Simulation::setBondRadius(BondIndex b, double rb) {
    if (!m_bonds || b >= m_bonds->size())
        throw ParameterError("bond: index " + std::to_string(b) + " does not exist");
    requirePositive("bond.radius", rb);
    m_bonds->radius[b] = rb;
    m_impl->forcesCurrent = false;
}

pbond::Deformation Simulation::bondDeformation(BondIndex b) const {
    const BondStore& bs = *m_bonds;
    const auto& pos = m_particles.position();
    const double dist = (pos[bs.j[b]] - pos[bs.i[b]]).norm();
    return {dist - bs.restLength[b], bs.shear[b].norm(), std::abs(bs.twist[b]), bs.bend[b].norm()};
}

pbond::Stress Simulation::bondStress(BondIndex b) const {
    const BondStore& bs = *m_bonds;
    return pbond::stressFromDeformation(bondDeformation(b), bs.radius[b], bs.knBar[b], bs.ksBar[b]);
}

std::vector<std::string> Simulation::effects() const {
    std::vector<std::string> out;
    if (m_bonds) out.push_back("bonds");
    if (m_impl->contactMaterial) out.push_back("contacts");
    if (!m_impl->walls.empty()) out.push_back("walls");
    if (m_impl->servo) out.push_back("servo");
    if (m_impl->hasGravity) out.push_back("gravity");
    if (!m_impl->loads.empty()) out.push_back("loads");
    return out;
}

std::vector<ContactRecord> Simulation::contactRecords() const {
    std::vector<ContactRecord> out;
    const Impl& im = *m_impl;
    const auto& pos = m_particles.position();
    const auto& rad = m_particles.radius();
    for (std::size_t k = 0; k < im.pairNormal.size(); ++k) {
        if (im.pairNormal[k] <= 0.0) continue;
        const ParticleIndex i = im.pairI[k], j = im.pairJ[k];
        const Vec3 nrm = (pos[j] - pos[i]).normalized();
        const double overlap = rad[i] + rad[j] - (pos[j] - pos[i]).norm();
        out.push_back(
            {i, j, -1, im.pairNormal[k], im.pairShear[k], pos[i] + (rad[i] - 0.5 * overlap) * nrm});
    }
    for (std::size_t w = 0; w < im.walls.size(); ++w) {
        const auto& wd = im.walls[w];
        for (std::size_t p = 0; p < wd.normalForce.size(); ++p) {
            if (wd.normalForce[p] <= 0.0) continue;
            out.push_back({static_cast<ParticleIndex>(p), static_cast<ParticleIndex>(p),
                           static_cast<int>(w), wd.normalForce[p], wd.shear[p],
                           pos[p] - rad[p] * wd.wall.normal});
        }
    }
    return out;
}

std::uint64_t Simulation::stateHash() const {
    std::uint64_t h = 1469598103934665603ull;
    const auto& ps = m_particles;
    hashBytes(h, ps.position().data(), ps.size() * sizeof(Vec3));
    hashBytes(h, ps.velocity().data(), ps.size() * sizeof(Vec3));
    hashBytes(h, ps.angularVelocity().data(), ps.size() * sizeof(Vec3));
    if (m_bonds) {
        hashBytes(h, m_bonds->radius.data(), m_bonds->size() * sizeof(double));
        hashBytes(h, m_bonds->state.data(), m_bonds->size() * sizeof(BondState));
    }
    for (const auto& wd : m_impl->walls) hashBytes(h, wd.wall.point.data(), sizeof(Vec3));
    return h;
}

}  // namespace agedem::engine
