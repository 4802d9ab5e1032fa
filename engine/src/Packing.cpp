/// Packing generator in named phases: placement, locality sort, growth to jamming, unloading,
/// statistics. See Packing.hpp for the contract; the minimiser is packing/FireMinimiser.

#include <agedem/engine/NeighbourGrid.hpp>
#include <agedem/engine/Packing.hpp>
#include <agedem/engine/Random.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "Hash.hpp"
#include "packing/FireMinimiser.hpp"
#include "packing/PackingDetail.hpp"

namespace agedem::engine {

using detail::Boundary;
using detail::checkOpenRange;
using detail::checkPositive;
using detail::FireMinimiser;
using detail::reject;

namespace {

constexpr double kPi = std::numbers::pi;
// Radius servo (see FireMinimiser::minimise): fraction of the pressure error corrected per FIRE
// iteration (slow against the relaxation time of a jammed packing, so that the servo does not
// oscillate), and the largest relative growth per iteration (overlaps created per iteration
// stay a small fraction of a radius, removed within a few iterations while unjammed).
constexpr double kServoGain = 0.002;
constexpr double kMaxGrowthRate = 2e-4;

void validateDomain(const PackingDomain& domain) {
    if (const auto* box = std::get_if<BoxDomain>(&domain)) {
        detail::checkFinite("packing.box.lo", box->lo);
        detail::checkFinite("packing.box.hi", box->hi);
        for (int k = 0; k < 3; ++k)
            if (!(box->hi[k] > box->lo[k]))
                reject("packing.box.hi", "must be > packing.box.lo in every component",
                       box->hi[k] - box->lo[k]);
    } else if (const auto* cyl = std::get_if<CylinderDomain>(&domain)) {
        detail::checkFinite("packing.cylinder.centre", cyl->centre);
        checkPositive("packing.cylinder.radius", cyl->radius);
        checkPositive("packing.cylinder.height", cyl->height);
    } else {
        const auto& h = std::get<HemisphereDomain>(domain);
        detail::checkFinite("packing.hemisphere.centre", h.centre);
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
        detail::checkFinite("packing.radius.origin", f.origin);
        if (f.kind == RadiusField::Kind::Planar) {
            detail::checkFinite("packing.radius.normal", f.normal);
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

// ---- phases of generatePacking ----------------------------------------------------------------

/// Particles placed in the domain, with radii already at the nominal scale.
struct Placement {
    std::vector<Vec3> x;
    std::vector<double> r;
    double solid = 0.0;         // nominal solid volume before the count scaling, m^3
    double nominalScale = 1.0;  // common factor applied to the field radii
};

/// 1. Placement. Candidate centres uniform in the bounding box, kept when inside the domain
///    and with probability (r_min / r(x))^3, i.e. number density ~ 1 / r(x)^3: the local
///    solid fraction is then uniform whatever the grading.
Placement placeParticles(const PackingSpec& spec, const Vec3& lo, const Vec3& hi,
                         double solidTarget) {
    const RadiusField& field = spec.radius;
    PortableRng rng(spec.seed);  // raw mt19937_64 bits mapped to [0, 1) (Random.hpp)
    Placement pl;
    std::vector<Vec3>& x = pl.x;
    std::vector<double>& r = pl.r;
    double& solid = pl.solid;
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
    pl.nominalScale = nominalScale;
    return pl;
}

/// Orders particles along the cells of a coarse grid (z, y, x) so that neighbours are close in
/// memory; deterministic (stable sort on the cell key).
void sortForLocality(std::vector<Vec3>& x, std::vector<double>& r, const Vec3& lo, const Vec3& hi) {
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

/// Result of the growth phase.
struct Jamming {
    FireMinimiser::Measures measures;
    bool converged = false;
};

/// 2. Growth from the loose start to the jammed target pressure: a servo on the common radius
///    scale, like PFC's radius-expansion genesis, with a FIRE minimisation after every step.
Jamming growToJamming(FireMinimiser& relax, const PackingSpec& spec) {
    // Target pressure: sum over contacts of overlap / mean radius per particle, with an
    // isostatic coordination ~6 (3 contacts per particle) at the requested mean overlap.
    const double target = 3.0 * spec.jammedOverlap;
    Jamming j;
    while (relax.iterations() < spec.maxIterations) {
        // Chunks of 2000 iterations: each restarts FIRE (v = 0, alpha = alpha0), which bounds
        // the inertial drift FIRE builds up under a moving (servo) energy landscape.
        const long chunk = std::min(spec.maxIterations - relax.iterations(), 2000L);
        j.measures = relax.minimise(target, spec.forceRatio, kServoGain, kMaxGrowthRate, chunk);
        if (std::abs(j.measures.pressure - target) < 0.1 * target &&
            j.measures.ratio < spec.forceRatio) {
            j.converged = true;
            break;
        }
    }
    return j;
}

/// 3. Unload: one common shrink factor (1 - s). A pair overlap d becomes
///    d - s (r1 + r2) and its bound b min(r1, r2) (1 - s), so s >= (d - b rmin) /
///    (r1 + r2 - b rmin) for every pair, and s >= (d_w - b r) / (r (1 - b)) for every boundary
///    contact. The smallest such s leaves the worst contact exactly at the bound and the rest
///    as small gaps; an unloaded packing needs no further relaxation.
void unload(FireMinimiser& relax, double maxOverlapFraction) {
    const double b = maxOverlapFraction * (1.0 - 1e-9);
    for (int pass = 0; pass < 5; ++pass) {
        const double s = relax.unloadShrink(b);
        if (s <= 0.0) break;
        relax.scaleRadii(1.0 - s);
    }
}

/// 4. Statistics of the final packing (m: measures of the unloaded state).
void finalStatistics(const PackingSpec& spec, const PackingResult& out,
                     const FireMinimiser::Measures& m, PackingStats& stats) {
    const double n = static_cast<double>(out.radii.size());
    stats.count = out.radii.size();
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
    stats.porosity = 1.0 - sumV / stats.domainVolume;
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
}

}  // namespace

PackingResult generatePacking(const PackingSpec& spec) {
    const auto start = std::chrono::steady_clock::now();
    validateSpec(spec);

    const double volume = domainVolume(spec.domain);
    const double solidTarget = (1.0 - spec.porosity) * volume;
    Vec3 lo, hi;
    detail::boundingBox(spec.domain, lo, hi);

    Placement pl = placeParticles(spec, lo, hi, solidTarget);
    sortForLocality(pl.x, pl.r, lo, hi);

    // Loose start at solid fraction 0.25.
    const double ns = pl.nominalScale;
    const double phiNominal = std::min(0.999, pl.solid * ns * ns * ns / volume);
    const double startScale = std::cbrt(std::min(1.0, 0.25 / phiNominal));
    FireMinimiser relax(std::move(pl.x), std::move(pl.r), detail::boundariesOf(spec.domain),
                        startScale);
    const Jamming jam = growToJamming(relax, spec);
    PackingStats stats;
    stats.converged = jam.converged;
    stats.finalForceRatio = jam.measures.ratio;
    stats.stressIsotropy = isotropy(relax.stressTensor());
    double jammedSolid = 0.0;
    for (double ri : relax.radii()) jammedSolid += 4.0 / 3.0 * kPi * ri * ri * ri;
    stats.jammedPorosity = 1.0 - jammedSolid / volume;

    unload(relax, spec.maxOverlapFraction);
    const FireMinimiser::Measures m = relax.computeForces();

    PackingResult out;
    out.positions = relax.positions();
    out.radii = relax.radii();
    stats.domainVolume = volume;
    stats.radiusScale = ns * relax.scale();
    finalStatistics(spec, out, m, stats);
    stats.iterations = relax.iterations();
    stats.neighbourRebuilds = relax.rebuilds();
    {
        std::ostringstream os;
        os << (jam.converged ? "jammed state converged"
                             : "iteration budget exhausted before convergence")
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
    detail::Fnv1a h;
    for (const Vec3& p : packing.positions)
        for (int k = 0; k < 3; ++k) h.value(p[k]);
    for (double r : packing.radii) h.value(r);
    return h.digest();
}

}  // namespace agedem::engine
