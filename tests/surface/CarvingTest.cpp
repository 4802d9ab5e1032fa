#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <agedem/surface/Carving.hpp>
#include <agedem/surface/Statistics.hpp>
#include <agedem/surface/SurfaceGenerator.hpp>

namespace agedem::surface {
namespace {

struct Cloud {
    std::vector<double> x, y, z, r;
};

/// Square lattice layers of equal spheres (in-plane spacing 2 r) filling a cylinder of the
/// given radius (m) from z = zBottom to zTop (m), centred on (0, 0). Layers are dz apart; with
/// staggered = true, successive layers shift by (0,0), (r,r), (r,0), (0,r) so that the vertical
/// projection has no holes (the spheres then overlap, which carving does not care about).
Cloud latticeDisk(double radius, double zBottom, double zTop, double r, bool staggered = false) {
    Cloud c;
    const double dz = staggered ? r : 2.0 * r;
    const int nxy = static_cast<int>(radius / (2.0 * r)) + 1;
    const int nz = static_cast<int>(std::round((zTop - zBottom) / dz));
    const double shiftX[4] = {0.0, r, r, 0.0};
    const double shiftY[4] = {0.0, r, 0.0, r};
    for (int k = 0; k <= nz; ++k) {
        const double sx = staggered ? shiftX[k % 4] : 0.0;
        const double sy = staggered ? shiftY[k % 4] : 0.0;
        for (int j = -nxy; j <= nxy; ++j) {
            for (int i = -nxy; i <= nxy; ++i) {
                const double px = 2.0 * r * i + sx;
                const double py = 2.0 * r * j + sy;
                if (px * px + py * py > radius * radius) continue;
                c.x.push_back(px);
                c.y.push_back(py);
                c.z.push_back(zBottom + dz * k);
                c.r.push_back(r);
            }
        }
    }
    return c;
}

/// Random (overlapping) cloud: uniform in a box, radii in [0.5, 1] rMax.
Cloud randomCloud(std::size_t n, double half, double zLo, double zHi, double rMax,
                  std::uint64_t seed) {
    std::mt19937_64 eng(seed);
    auto u = [&eng]() { return static_cast<double>(eng() >> 11) / 9007199254740992.0; };
    Cloud c;
    for (std::size_t i = 0; i < n; ++i) {
        c.x.push_back(-half + 2.0 * half * u());
        c.y.push_back(-half + 2.0 * half * u());
        c.z.push_back(zLo + (zHi - zLo) * u());
        c.r.push_back(rMax * (0.5 + 0.5 * u()));
    }
    return c;
}

PsdParameters smallParams() {
    PsdParameters p;
    p.hurst = 0.8;
    p.rollOff = 0.5e6;
    p.rmsHeight = 621e-9;
    p.size = 10e-6;
    p.grid = 64;
    return p;
}

TEST(Carving, FlatSurfaceKeepsExactlyTheExpectedSet) {
    const HeightMap flat(16, 10e-6);  // h = 0 everywhere
    const double r = 0.2e-6;
    // Layers at z = 0, 0.4, 0.8, ... um; the datum 0.9 um cuts the z = 0.8 layer above its centre.
    const Cloud c = latticeDisk(4e-6, 0.0, 2e-6, r);
    CarveOptions opt;
    opt.datumZ = 0.9e-6;
    opt.rule = CarveRule::CentreBelow;
    const CarveResult centre = carveParticles(c.x, c.y, c.z, c.r, flat, opt);
    opt.rule = CarveRule::WholeParticleBelow;
    const CarveResult whole = carveParticles(c.x, c.y, c.z, c.r, flat, opt);
    std::size_t expectCentre = 0, expectWhole = 0;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        const bool kc = c.z[i] <= opt.datumZ;
        const bool kw = c.z[i] + c.r[i] <= opt.datumZ;
        EXPECT_EQ(centre.keep[i] != 0, kc) << i;
        EXPECT_EQ(whole.keep[i] != 0, kw) << i;
        expectCentre += kc ? 1 : 0;
        expectWhole += kw ? 1 : 0;
    }
    EXPECT_EQ(centre.kept, expectCentre);
    EXPECT_EQ(whole.kept, expectWhole);
    EXPECT_EQ(centre.kept + centre.removed, c.x.size());
    EXPECT_GT(centre.kept, whole.kept);  // layer at z = 0.8 um: centre below, top above
    // Flat surface: the envelope of the whole rule never pokes through the datum.
    EXPECT_LE(whole.envelopeMean, opt.datumZ);
    EXPECT_LT(whole.surfaceRms, 1e-12 * opt.datumZ);
}

TEST(Carving, KeepsOnlyParticlesBelowTheRoughSurface) {
    const HeightMap h = SurfaceGenerator(smallParams()).generate(21);
    const Cloud c = randomCloud(20000, 6e-6, -2e-6, 2e-6, 0.25e-6, 5);
    CarveOptions opt;
    opt.datumZ = 0.3e-6;
    opt.mapCentreX = 1e-6;  // the map is shifted; surfaceHeightAt must honour it
    opt.mapCentreY = -2e-6;
    opt.rule = CarveRule::CentreBelow;
    const CarveResult centre = carveParticles(c.x, c.y, c.z, c.r, h, opt);
    opt.rule = CarveRule::WholeParticleBelow;
    const CarveResult whole = carveParticles(c.x, c.y, c.z, c.r, h, opt);
    const double half = 0.5 * h.size();
    std::size_t wholeKept = 0;
    double worstAll = -HUGE_VAL;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        // Independent evaluation of the surface at the centre.
        const double s =
            opt.datumZ + h.heightAt(c.x[i] - opt.mapCentreX + half, c.y[i] - opt.mapCentreY + half);
        EXPECT_EQ(centre.keep[i] != 0, c.z[i] <= s) << i;
        if (whole.keep[i] == 0) continue;
        ++wholeKept;
        EXPECT_NE(centre.keep[i], 0) << i;  // whole-below implies centre-below
        // Dense check of the cap: the sampled rule may only miss by a sliver.
        double worst = -HUGE_VAL;
        for (int ring = 0; ring <= 10; ++ring) {
            const double rho = 0.1 * ring * c.r[i];
            for (int k = 0; k < 72; ++k) {
                const double a = 2.0 * std::numbers::pi * k / 72.0;
                const double px = c.x[i] + rho * std::cos(a);
                const double py = c.y[i] + rho * std::sin(a);
                const double top = c.z[i] + std::sqrt(c.r[i] * c.r[i] - rho * rho);
                worst = std::max(worst, top - surfaceHeightAt(h, opt, px, py));
            }
        }
        EXPECT_LT(worst, 0.01 * c.r[i]) << i;
        worstAll = std::max(worstAll, worst / c.r[i]);
    }
    EXPECT_EQ(whole.kept, wholeKept);
    RecordProperty("worst_cap_miss_over_r", std::to_string(worstAll));
    std::printf("worst cap miss / r = %g\n", worstAll);
    EXPECT_GT(whole.kept, 1000u);
    EXPECT_LT(whole.kept, centre.kept);
}

// Fine particles resolve a smooth rough surface: the carved envelope reproduces the target
// crop RMS and follows its shape; the centre rule sits above the whole rule by about r.
TEST(Carving, CarvedEnvelopeReproducesTargetRms) {
    PsdParameters p = smallParams();
    p.shortCutoff = 2e6;  // wavelengths >= 3.1 um, >> particle radius
    const HeightMap h = SurfaceGenerator(p).generate(3);
    const double r = 0.08e-6;
    const Cloud c = latticeDisk(4.5e-6, -3e-6, 3e-6, r, true);
    CarveOptions opt;
    opt.datumZ = 0.0;
    const CarveResult centre = carveParticles(c.x, c.y, c.z, c.r, h, opt);
    opt.rule = CarveRule::WholeParticleBelow;
    const CarveResult whole = carveParticles(c.x, c.y, c.z, c.r, h, opt);
    std::printf("carved/target RMS: centre %.4f whole %.4f; corr %.4f %.4f; shift/r %.3f\n",
                centre.envelopeRms / centre.surfaceRms, whole.envelopeRms / whole.surfaceRms,
                centre.correlation, whole.correlation,
                (centre.envelopeMean - whole.envelopeMean) / r);
    for (const CarveResult* res : {&centre, &whole}) {
        EXPECT_EQ(res->uncoveredSamples, 0u);
        EXPECT_GT(res->samples, 5000u);
        EXPECT_NEAR(res->envelopeRms / res->surfaceRms, 1.0, 0.05);
        EXPECT_GT(res->correlation, 0.98);
    }
    const double shift = centre.envelopeMean - whole.envelopeMean;
    EXPECT_GT(shift, 0.5 * r);
    EXPECT_LT(shift, 3.0 * r);
    EXPECT_NEAR(centre.surfaceMean, cropStatistics(h, 5e-6, 5e-6, centre.sampleRadius).mean,
                0.02 * p.rmsHeight);
}

TEST(Carving, RejectsBadInput) {
    const HeightMap flat(8, 1e-6);
    std::vector<double> a{0.0, 1.0}, b{0.0};
    std::vector<double> rBad{0.1, -0.1};
    try {
        (void)carveParticles(a, b, a, a, flat, {});
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("carve.y"), std::string::npos);
    }
    try {
        (void)carveParticles(a, a, a, rBad, flat, {});
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("carve.r"), std::string::npos);
    }
}

}  // namespace
}  // namespace agedem::surface
