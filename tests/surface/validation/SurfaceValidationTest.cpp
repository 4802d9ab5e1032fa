// Long surface checks (label `validation`, opt-in: ctest -L validation). They print the
// numbers quoted in the surface module's notes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include <agedem/surface/Carving.hpp>
#include <agedem/surface/PowerSpectrum.hpp>
#include <agedem/surface/Statistics.hpp>
#include <agedem/surface/SurfaceGenerator.hpp>

namespace agedem::surface {
namespace {

PsdParameters paperParams(int grid) {
    PsdParameters p;
    p.hurst = 0.8;
    p.rollOff = 0.5e6;
    p.rmsHeight = 621e-9;
    p.size = 50e-6;
    p.grid = grid;
    return p;
}

// Pitfall 6: a 50 um disk cropped from a periodic 50 um square scatters around the target.
TEST(SurfaceValidation, CropRmsScatterOverSeeds) {
    const SurfaceGenerator gen(paperParams(256));
    std::vector<double> rms;
    for (std::uint64_t s = 1; s <= 50; ++s) {
        const HeightMap h = gen.generate(s);
        rms.push_back(cropStatistics(h, 25e-6, 25e-6, 25e-6).rms / 621e-9);
    }
    double mean = 0.0;
    for (double v : rms) mean += v;
    mean /= static_cast<double>(rms.size());
    const auto [lo, hi] = std::minmax_element(rms.begin(), rms.end());
    std::printf("crop RMS / target over 50 seeds: mean %.4f, min %.4f, max %.4f\n", mean, *lo, *hi);
    EXPECT_NEAR(mean, 1.0, 0.03);
    EXPECT_GT(*lo, 0.8);
    EXPECT_LT(*hi, 1.2);
}

// Gaussian BAC at the paper's grid over many seeds, including the upper-20 % cut (0.842 sigma).
TEST(SurfaceValidation, BearingAreaAtPaperGrid) {
    const SurfaceGenerator gen(paperParams(512));
    double p1 = 0.0, p2 = 0.0, cut = 0.0, skew2 = 0.0;
    const int seeds = 100;
    for (int s = 0; s < seeds; ++s) {
        const HeightMap h = gen.generate(static_cast<std::uint64_t>(s + 500));
        p1 += fractionAbove(h, 621e-9);
        p2 += fractionAbove(h, 2.0 * 621e-9);
        cut += levelWithFractionAbove(h, 0.2) / 621e-9;
        const double sk = roughness(h).skewness;
        skew2 += sk * sk;
    }
    std::printf("P(h>s) %.4f  P(h>2s) %.4f  z_20/s %.4f  rms skewness %.3f\n", p1 / seeds,
                p2 / seeds, cut / seeds, std::sqrt(skew2 / seeds));
    EXPECT_NEAR(p1 / seeds, 0.1587, 0.01);
    EXPECT_NEAR(p2 / seeds, 0.0228, 0.005);
    EXPECT_NEAR(cut / seeds, 0.8416, 0.02);
}

// Closed-form RMS and slope versus the discrete sum as the box grows (pitfall 5).
TEST(SurfaceValidation, ClosedFormConvergesWithBoxSize) {
    for (double factor : {1.0, 4.0, 16.0}) {
        PsdParameters p = paperParams(static_cast<int>(512 * factor));
        p.size = 50e-6 * factor;
        p.shortCutoff = 8.73e6;
        const SelfAffinePsd psd(p);
        const double qL = 2.0 * std::numbers::pi / p.size;
        const double rv = psd.continuumVariance(qL) / psd.discreteVariance();
        const double rs = psd.continuumMeanSquareSlope(qL) / psd.discreteMeanSquareSlope();
        std::printf("L = %5.0f um: closed/discrete variance %.5f, mean-square slope %.5f\n",
                    p.size * 1e6, rv, rs);
        EXPECT_NEAR(rv, 1.0, 0.03 / factor);
        EXPECT_NEAR(rs, 1.0, 0.03 / factor);
    }
}

// Carving at the paper's scale: 50 um disk of 0.18 um-radius particles, q_s = 8.73 /um.
TEST(SurfaceValidation, CarvingAtPaperScale) {
    PsdParameters p = paperParams(512);
    p.shortCutoff = 8.73e6;
    const HeightMap h = SurfaceGenerator(p).generate(1);
    const double r = 0.18e-6;
    std::vector<double> x, y, z, rad;
    // Staggered square layers (shift (0,0), (r,r), (r,0), (0,r)), dz = r: no projection holes.
    const double sx[4] = {0.0, r, r, 0.0};
    const double sy[4] = {0.0, r, 0.0, r};
    const int nxy = static_cast<int>(25e-6 / (2.0 * r)) + 1;
    for (int k = 0; k * r <= 6e-6; ++k) {
        for (int j = -nxy; j <= nxy; ++j) {
            for (int i = -nxy; i <= nxy; ++i) {
                const double px = 2.0 * r * i + sx[k % 4];
                const double py = 2.0 * r * j + sy[k % 4];
                if (px * px + py * py > 25e-6 * 25e-6) continue;
                x.push_back(px);
                y.push_back(py);
                z.push_back(-3e-6 + k * r);
                rad.push_back(r);
            }
        }
    }
    const CropStatistics crop = cropStatistics(h, 25e-6, 25e-6, 24e-6);
    for (CarveRule rule : {CarveRule::CentreBelow, CarveRule::WholeParticleBelow}) {
        CarveOptions opt;
        opt.rule = rule;
        opt.sampleRadius = 24e-6;
        const CarveResult res = carveParticles(x, y, z, rad, h, opt);
        std::printf(
            "%s: %zu of %zu kept; envelope RMS %.1f nm vs surface %.1f nm (crop %.1f nm), corr "
            "%.4f, envelope mean %+.1f nm\n",
            rule == CarveRule::CentreBelow ? "centre-below" : "whole-below", res.kept, x.size(),
            res.envelopeRms * 1e9, res.surfaceRms * 1e9, crop.rms * 1e9, res.correlation,
            (res.envelopeMean - res.surfaceMean) * 1e9);
        EXPECT_NEAR(res.envelopeRms / res.surfaceRms, 1.0, 0.05);
        EXPECT_GT(res.correlation, 0.97);
    }
}

}  // namespace
}  // namespace agedem::surface
