/// The paper's two packings (Section 3 half-grain; Section 4.3 contact disk), with wall times.
/// Run: ctest -L validation -R PaperPacking --output-on-failure   (or the executable directly)
///
/// Radius or diameter? (arithmetic on the paper's Table 2 and Section 4.3 figures)
///  * Half-grain: V = 2/3 pi (0.4 mm)^3 = 1.340e-10 m^3. With 13,080 particles and solid fraction
///    0.6, the r.m.s.-cube radius <r^3>^(1/3) = 11.4 um. A 9.95 um *diameter* would give a solid
///    fraction ~0.07, so 9.95 um (and 6-16 um) are radii. A graded field
///    r = 6 + 10 (min(d/R, 1))^2 um (d: distance from the contact pole; 16 um from the middle of
///    the grain outwards) fills the volume with 13,080 particles at solid fraction 0.60 (local
///    density estimate), number-mean radius 10.4 um: close to the paper's 9.95 um.
///  * Contact disk: V = pi (25 um)^2 6 um = 1.178e-14 m^3. 20,583 spheres of radius 0.36 um fill
///    only 34 % of it (diameter 0.36 um: 4 %), so 0.36 um is a radius, but the count and radius
///    are not both compatible with a dense packing: at the jammed porosity ~0.39 the 20,583
///    particles have a mean radius ~0.43 um, or radius 0.36 um needs ~35,000 particles.
///    ContactDiskPaperCount builds the first reading, ContactDiskPaperRadius the second.

#include <agedem/engine/Packing.hpp>
#include <agedem/test/PaperPackings.hpp>

#include <gtest/gtest.h>

#include <cstdio>

using namespace agedem::engine;
using agedem::test::paperContactDiskSpec;
using agedem::test::paperHalfGrainSpec;

namespace {

void report(const char* name, const PackingStats& s) {
    std::printf(
        "[paper-packing] %s: n=%zu porosity=%.4f (jammed %.4f) mean r=%.4g m (min %.3g, max "
        "%.3g) scale=%.4f maxOverlap=%.2e wallOverlap=%.2e gapTol=%.3g m Z=%.2f rattlers=%.3f "
        "stressIso=%.3f fabricIso=%.3f forceRatio=%.1e iterations=%ld converged=%d "
        "wall time=%.2f s\n",
        name, s.count, s.porosity, s.jammedPorosity, s.meanRadius, s.minRadius, s.maxRadius,
        s.radiusScale, s.maxOverlapFraction, s.maxWallOverlapFraction, s.gapTolerance,
        s.meanCoordination, s.rattlerFraction, s.stressIsotropy, s.fabricIsotropy,
        s.finalForceRatio, s.iterations, int(s.converged), s.wallSeconds);
}

void checkCommon(const PackingSpec& spec, const PackingStats& s) {
    EXPECT_TRUE(s.converged) << s.message;
    EXPECT_LE(s.maxOverlapFraction, spec.maxOverlapFraction);
    EXPECT_LE(s.maxWallOverlapFraction, spec.maxOverlapFraction);
    EXPECT_GT(s.porosity, 0.33);
    EXPECT_LT(s.porosity, 0.46);
    EXPECT_GT(s.meanCoordination, 4.5);
    EXPECT_LT(s.rattlerFraction, 0.08);
    EXPECT_GT(s.stressIsotropy, 0.6);
    EXPECT_GT(s.fabricIsotropy, 0.6);
    EXPECT_LT(s.wallSeconds, 600.0);  // hang guard only: timings are printed, machines are shared
}

}  // namespace

TEST(PaperPacking, HalfGrain) {
    const PackingSpec spec = paperHalfGrainSpec(1);
    const PackingResult r = generatePacking(spec);
    report("half-grain", r.stats);
    checkCommon(spec, r.stats);
    EXPECT_EQ(r.stats.count, 13080u);
    // Paper: ~6 um near the contact, ~16 um in the middle, 9.95 um average (radii).
    EXPECT_GT(r.stats.meanRadius, 8.5e-6);
    EXPECT_LT(r.stats.meanRadius, 12e-6);
    EXPECT_GT(r.stats.minRadius, 4.5e-6);
    EXPECT_LT(r.stats.maxRadius, 20e-6);
}

TEST(PaperPacking, ContactDiskPaperCount) {
    const PackingSpec spec = paperContactDiskSpec(1, true);
    const PackingResult r = generatePacking(spec);
    report("contact disk, 20583 particles", r.stats);
    checkCommon(spec, r.stats);
    EXPECT_EQ(r.stats.count, 20583u);
    EXPECT_GT(r.stats.meanRadius, 0.36e-6);
    EXPECT_LT(r.stats.meanRadius, 0.50e-6);
}

TEST(PaperPacking, ContactDiskPaperRadius) {
    const PackingSpec spec = paperContactDiskSpec(1, false);
    const PackingResult r = generatePacking(spec);
    report("contact disk, radius 0.36 um", r.stats);
    checkCommon(spec, r.stats);
    EXPECT_NEAR(r.stats.meanRadius, 0.36e-6, 0.03e-6);
}
