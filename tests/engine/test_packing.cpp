/// Packing generator: parameter validation, bounds on count / radius field / porosity /
/// overlap / isotropy, determinism, neighbour pairs, loading into a ParticleStore.
/// Bonds are not created here (Simulation::bondNeighbours is the lead's); the bondable pairs
/// are checked with nearPairs(), which is what bondNeighbours(material, gapTolerance) must bond.

#include <agedem/engine/Packing.hpp>
#include <agedem/engine/Simulation.hpp>
#include <agedem/test/PaperPackings.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using namespace agedem::engine;
using agedem::test::paperContactDiskSpec;
using agedem::test::paperHalfGrainSpec;

namespace {

void print(const char* name, const PackingStats& s) {
    std::printf(
        "[packing] %s: n=%zu porosity=%.4f (jammed %.4f) rmean=%.4g scale=%.4f maxOv=%.2e "
        "wallOv=%.2e Z=%.2f rattlers=%.3f stressIso=%.3f fabricIso=%.3f ratio=%.1e it=%ld "
        "t=%.2fs\n",
        name, s.count, s.porosity, s.jammedPorosity, s.meanRadius, s.radiusScale,
        s.maxOverlapFraction, s.maxWallOverlapFraction, s.meanCoordination, s.rattlerFraction,
        s.stressIsotropy, s.fabricIsotropy, s.finalForceRatio, s.iterations, s.wallSeconds);
}

template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const ParameterError& e) {
        return e.what();
    }
    return "<no ParameterError>";
}

PackingSpec boxSpec(std::size_t n, std::uint64_t seed) {
    PackingSpec spec;
    BoxDomain box;
    // Side for porosity ~0.4 with unit mean radius: n (4/3 pi) (1 + spread^2) / 0.6.
    const double side =
        std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * std::numbers::pi * 1.04 / 0.6);
    box.lo = Vec3(-1.0, 2.0, 0.5);
    box.hi = box.lo + Vec3::Constant(side);
    spec.domain = box;
    spec.radius = RadiusField::uniform(1.0, 0.2);
    spec.count = n;
    spec.porosity = 0.40;
    spec.seed = seed;
    return spec;
}

/// Every particle inside the domain up to the overlap bound: inward boundary distance of the
/// centre >= r (1 - bound) for every boundary (checked through domainContains).
bool allInside(const PackingSpec& spec, const PackingResult& r, double bound) {
    for (std::size_t i = 0; i < r.radii.size(); ++i)
        if (!domainContains(spec.domain, r.positions[i], r.radii[i] * (1.0 - bound) * 0.999999))
            return false;
    return true;
}

double maxPairOverlap(const PackingResult& r) {
    double m = 0.0;
    for (const auto& [i, j] : nearPairs(r.positions, r.radii, 0.0)) {
        const double d = (r.positions[j] - r.positions[i]).norm();
        m = std::max(m, (r.radii[i] + r.radii[j] - d) / std::min(r.radii[i], r.radii[j]));
    }
    return m;
}

}  // namespace

TEST(Packing, RejectsBadParametersNamingThem) {
    PackingSpec s = boxSpec(100, 1);
    {
        PackingSpec t = s;
        HemisphereDomain h;
        h.radius = -1.0;
        t.domain = h;
        EXPECT_NE(
            errorOf([&] { generatePacking(t); }).find("packing.hemisphere.radius: must be > 0"),
            std::string::npos);
    }
    {
        PackingSpec t = s;
        BoxDomain b;
        b.lo = Vec3(0, 0, 0);
        b.hi = Vec3(1, -1, 1);
        t.domain = b;
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.box.hi"), std::string::npos);
    }
    {
        PackingSpec t = s;
        CylinderDomain c;
        c.height = 0.0;
        t.domain = c;
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.cylinder.height"),
                  std::string::npos);
    }
    {
        PackingSpec t = s;
        t.radius = RadiusField::uniform(0.0);
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.radius.radius"),
                  std::string::npos);
    }
    {
        PackingSpec t = s;
        t.radius = RadiusField::uniform(1.0, 1.0);
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.radius.relativeSpread"),
                  std::string::npos);
    }
    {
        PackingSpec t = s;
        t.radius = RadiusField::radial(Vec3::Zero(), 1.0, 2.0, -3.0);
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.radius.length"),
                  std::string::npos);
    }
    {
        PackingSpec t = s;
        t.porosity = 1.0;
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.porosity"), std::string::npos);
    }
    {
        PackingSpec t = s;
        t.maxOverlapFraction = 0.0;
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.maxOverlapFraction"),
                  std::string::npos);
    }
    {
        PackingSpec t = s;
        t.radius = RadiusField::uniform(1e-4);  // ~1e12 particles in the box
        t.count = 0;
        EXPECT_NE(errorOf([&] { generatePacking(t); }).find("packing.radius"), std::string::npos);
    }
    EXPECT_NE(errorOf([&] { nearPairs({Vec3::Zero()}, {1.0}, -1.0); }).find("packing.gapTolerance"),
              std::string::npos);
}

TEST(Packing, DomainGeometry) {
    BoxDomain b;
    b.lo = Vec3(0, 0, 0);
    b.hi = Vec3(1, 2, 3);
    EXPECT_DOUBLE_EQ(domainVolume(b), 6.0);
    CylinderDomain c;
    c.radius = 2.0;
    c.height = 3.0;
    EXPECT_DOUBLE_EQ(domainVolume(c), std::numbers::pi * 12.0);
    EXPECT_TRUE(domainContains(c, Vec3(1.9, 0, 1.4)));
    EXPECT_FALSE(domainContains(c, Vec3(1.9, 0, 1.6)));
    EXPECT_FALSE(domainContains(c, Vec3(1.9, 0, 0), 0.2));
    HemisphereDomain h;
    h.centre = Vec3(0, 0, 1);
    h.radius = 2.0;
    h.domeUp = false;
    EXPECT_DOUBLE_EQ(domainVolume(h), 2.0 / 3.0 * std::numbers::pi * 8.0);
    EXPECT_TRUE(hemispherePole(h).isApprox(Vec3(0, 0, -1)));
    EXPECT_TRUE(domainContains(h, Vec3(0, 0, 0)));
    EXPECT_FALSE(domainContains(h, Vec3(0, 0, 1.5)));
    const RadiusField f = RadiusField::radial(Vec3::Zero(), 1.0, 3.0, 2.0, 2.0);
    EXPECT_DOUBLE_EQ(f.at(Vec3::Zero()), 1.0);
    EXPECT_DOUBLE_EQ(f.at(Vec3(1, 0, 0)), 1.5);
    EXPECT_DOUBLE_EQ(f.at(Vec3(0, 5, 0)), 3.0);
    const RadiusField p = RadiusField::planar(Vec3::Zero(), Vec3(0, 0, 2), 1.0, 3.0, 2.0);
    EXPECT_DOUBLE_EQ(p.at(Vec3(7, 7, -1)), 2.0);
}

// Uniform polydisperse box: count, radius bounds, porosity, overlap, isotropy, coordination.
TEST(Packing, BoxBounds) {
    const PackingSpec spec = boxSpec(1200, 7);
    const PackingResult r = generatePacking(spec);
    print("box1200", r.stats);
    const PackingStats& s = r.stats;
    ASSERT_EQ(r.positions.size(), 1200u);
    ASSERT_EQ(r.radii.size(), 1200u);
    EXPECT_EQ(s.count, 1200u);
    EXPECT_TRUE(s.converged) << s.message;
    // Radius field: every radius within the +-20 % spread of the scaled nominal radius.
    for (double ri : r.radii) {
        EXPECT_GE(ri, 0.8 * s.radiusScale * (1.0 - 1e-12));
        EXPECT_LE(ri, 1.2 * s.radiusScale * (1.0 + 1e-12));
    }
    EXPECT_NEAR(s.meanRadius / s.radiusScale, 1.0, 0.02);
    // Porosity of a small walled random packing (walls loosen the first layer): 0.35-0.45.
    EXPECT_GT(s.porosity, 0.35);
    EXPECT_LT(s.porosity, 0.45);
    // Overlap bound, recomputed independently.
    EXPECT_LE(s.maxOverlapFraction, spec.maxOverlapFraction);
    EXPECT_LE(maxPairOverlap(r), spec.maxOverlapFraction * (1.0 + 1e-9));
    EXPECT_LE(s.maxWallOverlapFraction, spec.maxOverlapFraction);
    EXPECT_TRUE(allInside(spec, r, spec.maxOverlapFraction));
    // Installed stress and contact fabric are isotropic to within 25 % / 15 %.
    EXPECT_GT(s.stressIsotropy, 0.75);
    EXPECT_GT(s.fabricIsotropy, 0.85);
    // A jammed frictionless packing is near isostatic (Z ~ 6) once the gaps are closed.
    EXPECT_GT(s.meanCoordination, 5.0);
    EXPECT_LT(s.meanCoordination, 8.0);
    EXPECT_LT(s.rattlerFraction, 0.06);
    EXPECT_EQ(s.contactPairs, nearPairs(r.positions, r.radii, s.gapTolerance).size());
}

TEST(Packing, SameSeedSameBitsDifferentSeedDiffers) {
    const PackingResult a = generatePacking(boxSpec(300, 11));
    const PackingResult b = generatePacking(boxSpec(300, 11));
    const PackingResult c = generatePacking(boxSpec(300, 12));
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t i = 0; i < a.positions.size(); ++i) {
        ASSERT_EQ(a.positions[i], b.positions[i]) << i;  // bit-identical
        ASSERT_EQ(a.radii[i], b.radii[i]) << i;
    }
    EXPECT_EQ(packingHash(a), packingHash(b));
    EXPECT_EQ(a.stats.iterations, b.stats.iterations);
    EXPECT_NE(packingHash(a), packingHash(c));
}

// Count from porosity: the field is honoured (scale ~1) and the count follows the volume.
TEST(Packing, CylinderCountFromPorosity) {
    PackingSpec spec;
    CylinderDomain c;
    c.centre = Vec3(1, 2, 3);
    c.radius = 8.0;
    c.height = 4.0;
    spec.domain = c;
    spec.radius = RadiusField::uniform(0.5, 0.25);
    spec.count = 0;
    spec.porosity = 0.40;
    spec.seed = 3;
    const PackingResult r = generatePacking(spec);
    print("cylinder", r.stats);
    const PackingStats& s = r.stats;
    // E[(1 + s (2u - 1))^3] = 1 + s^2 for u uniform in [0, 1).
    const double expected = (1.0 - spec.porosity) * domainVolume(c) /
                            (4.0 / 3.0 * std::numbers::pi * 0.125 * (1.0 + 0.25 * 0.25));
    EXPECT_NEAR(static_cast<double>(s.count) / expected, 1.0, 0.05);
    EXPECT_NEAR(s.radiusScale, 1.0, 0.06);
    EXPECT_GT(s.porosity, 0.35);
    EXPECT_LT(s.porosity, 0.47);
    EXPECT_LE(maxPairOverlap(r), spec.maxOverlapFraction * (1.0 + 1e-9));
    EXPECT_TRUE(allInside(spec, r, spec.maxOverlapFraction));
    EXPECT_GT(s.meanCoordination, 4.5);
    EXPECT_GT(s.stressIsotropy, 0.6);  // thin disk: walls on two sides
}

// Graded field in a hemisphere: radii follow the field at the particles' final positions.
TEST(Packing, HemisphereRadiusField) {
    PackingSpec spec;
    HemisphereDomain h;
    h.centre = Vec3::Zero();
    h.radius = 12.0;
    h.domeUp = true;
    spec.domain = h;
    const Vec3 pole = hemispherePole(h);
    spec.radius = RadiusField::radial(pole, 0.5, 1.2, 12.0, 1.0, 0.0);
    spec.count = 900;
    spec.porosity = 0.40;
    spec.seed = 5;
    const PackingResult r = generatePacking(spec);
    print("hemisphere", r.stats);
    const PackingStats& s = r.stats;
    ASSERT_EQ(s.count, 900u);
    EXPECT_LE(maxPairOverlap(r), spec.maxOverlapFraction * (1.0 + 1e-9));
    EXPECT_TRUE(allInside(spec, r, spec.maxOverlapFraction));
    // Per particle within 25 %, and the mean ratio within 3 %, of the scaled field at the
    // final position (particles move during relaxation; the field is evaluated at placement).
    double sumRatio = 0.0;
    for (std::size_t i = 0; i < r.radii.size(); ++i) {
        const double ratio = r.radii[i] / (s.radiusScale * spec.radius.at(r.positions[i]));
        EXPECT_NEAR(ratio, 1.0, 0.25) << i;
        sumRatio += ratio;
    }
    EXPECT_NEAR(sumRatio / static_cast<double>(r.radii.size()), 1.0, 0.03);
    // Number density ~ 1 / r^3: half the particles lie in the small-particle region near the pole
    // although it is a small part of the volume. Check that the solid fraction is uniform:
    // solid volume of particles within 6 of the pole / region volume vs the rest (region volume
    // of a ball of radius 6 about the pole inside the big sphere, lens formula, minus nothing:
    // the ball stays above the flat face).
    double solidNear = 0.0, solidFar = 0.0;
    for (std::size_t i = 0; i < r.radii.size(); ++i) {
        const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(r.radii[i], 3);
        ((r.positions[i] - pole).norm() < 6.0 ? solidNear : solidFar) += v;
    }
    // Lens of spheres R = 12 and a = 6 with centre distance 12: V = pi (R + a - d)^2
    // (d^2 + 2 d a - 3 a^2 + 2 d R + 6 a R - 3 R^2) / (12 d).
    const double R = 12.0, a = 6.0, d = 12.0;
    const double lens = std::numbers::pi * std::pow(R + a - d, 2) *
                        (d * d + 2 * d * a - 3 * a * a + 2 * d * R + 6 * a * R - 3 * R * R) /
                        (12.0 * d);
    const double phiNear = solidNear / lens;
    const double phiFar = solidFar / (domainVolume(h) - lens);
    std::printf("[packing] hemisphere solid fraction near pole %.3f, rest %.3f\n", phiNear, phiFar);
    EXPECT_NEAR(phiNear / phiFar, 1.0, 0.15);
}

TEST(Packing, NearPairsMatchesBruteForce) {
    const PackingResult r = generatePacking(boxSpec(200, 2));
    const double tol = 0.05;
    const auto pairs = nearPairs(r.positions, r.radii, tol);
    std::size_t brute = 0;
    for (std::size_t i = 0; i < r.radii.size(); ++i)
        for (std::size_t j = i + 1; j < r.radii.size(); ++j)
            if ((r.positions[j] - r.positions[i]).norm() <= r.radii[i] + r.radii[j] + tol) ++brute;
    EXPECT_EQ(pairs.size(), brute);
    EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
}

TEST(Packing, LoadsIntoParticleStore) {
    const PackingResult r = generatePacking(boxSpec(150, 4));
    ParticleStore store;
    store.add(Vec3(100, 100, 100), 1.0, 2650.0);
    const ParticleIndex first = loadPacking(r, store, 2650.0);
    EXPECT_EQ(first, 1u);
    ASSERT_EQ(store.size(), 151u);
    for (std::size_t i = 0; i < r.radii.size(); ++i) {
        EXPECT_EQ(store.radius()[first + i], r.radii[i]);
        EXPECT_EQ(store.position()[first + i], r.positions[i]);
    }
    EXPECT_NE(errorOf([&] { loadPacking(r, store, 0.0); }).find("packing.density"),
              std::string::npos);
}

TEST(Packing, PaperSpecs) {
    const PackingSpec g = paperHalfGrainSpec();
    const auto& h = std::get<HemisphereDomain>(g.domain);
    EXPECT_DOUBLE_EQ(h.radius, 0.4e-3);
    EXPECT_EQ(g.count, 13080u);
    EXPECT_NEAR(g.radius.at(hemispherePole(h)), 6e-6, 1e-15);
    EXPECT_NEAR(g.radius.at(h.centre), 16e-6, 1e-15);
    const PackingSpec d = paperContactDiskSpec();
    const auto& c = std::get<CylinderDomain>(d.domain);
    EXPECT_DOUBLE_EQ(2.0 * c.radius, 50e-6);
    EXPECT_DOUBLE_EQ(c.height, 6e-6);
    EXPECT_EQ(d.count, 20583u);
    EXPECT_EQ(paperContactDiskSpec(1, false).count, 0u);
}

// PFC-style genesis end to end: packing -> ParticleStore -> bondNeighbours at the packing's gap
// tolerance bonds exactly the pairs nearPairs() reports.
TEST(Packing, BondsTheNearPairs) {
    PackingSpec spec = boxSpec(400, 9);
    spec.radius = RadiusField::uniform(10e-6, 0.2);  // m
    BoxDomain box = std::get<BoxDomain>(spec.domain);
    box.lo *= 10e-6;
    box.hi *= 10e-6;
    spec.domain = box;
    const PackingResult r = generatePacking(spec);
    Simulation sim;
    loadPacking(r, sim.particles(), 2650.0);
    sim.enableBonds();
    StrengthDistribution strengths;
    const std::size_t bonds = sim.bondNeighbours(BondMaterial{}, r.stats.gapTolerance, strengths);
    EXPECT_EQ(bonds, r.stats.contactPairs);
    EXPECT_EQ(bonds, nearPairs(r.positions, r.radii, r.stats.gapTolerance).size());
    EXPECT_GT(2.0 * static_cast<double>(bonds) / 400.0, 4.5);
}
