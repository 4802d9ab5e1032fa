// Geometric similarity of Eq. 1 with a size-scaled beta1 (docs/calibration.md, "Carrying the
// core constants to the contact disk"): shrink every length of a scene by k, its forces by k^2
// (so every stress is unchanged) and beta1 by k. Bond stresses, stress ratios and strengths are
// then the same, dD/dt scales with D, so every bond's relative diameter D/D0 follows the same
// history in the same physical time: the scaled scene is the same run with displacements times
// k. This is the rule agedem uses to carry the core's constants to the finer contact disk.
//
// What "the same" means numerically: with k a power of two every scaling is exact in floating
// point, and every length the engine derives from the scene (stiffness E pi R^2 / (R1 + R2),
// density-scaled masses, the servo's speed cap, search cells, CVODE's absolute tolerance as a
// fraction of D0) scales with it, so the t = 0 equilibrium and the first failure from it agree
// to round-off. After the first relaxation the runs agree within the equilibrium noise, as in
// TimeScaleTest.cpp: damped relaxation amplifies last-bit differences (ClockFixtures.hpp,
// displacementNoise(), scaled here by k).
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace agedem::corrosion {
namespace {

using test::ClockScene;

constexpr double kLengthScale = 1.0 / 32.0;  ///< 10 um -> 0.31 um, the core-to-disk ratio
/// Relative agreement of the t = 0 equilibrium and of the first failure time: round-off.
constexpr double kRoundOff = 1e-9;
/// Event clock failure times after relaxations: within the equilibrium noise, as in
/// TimeScaleTest.cpp.
constexpr double kEventFailureTime = 0.01;

struct SimilarPair {
    ClockReport base, small;
    std::vector<engine::BondFailure> baseFailures, smallFailures;
};

SimilarPair runSimilarPair(const ClockSettings& settings, double beta1Scale) {
    const ClockScene c;
    SimilarPair p;
    {
        engine::Simulation sim = ClockScene::block();
        p.base = runClock(sim, c.law, settings);
        p.baseFailures = sim.failures();
    }
    const double k = kLengthScale;
    CorrosionLaw law = c.law;
    law.beta1 *= beta1Scale;
    engine::Simulation sim = test::clockBlock(ClockScene::kN, ClockScene::kLoad * k * k,
                                              ClockScene::kSigmaCMean, 11, 1e-5 * k);
    p.small = runClock(sim, law, settings);
    p.smallFailures = sim.failures();
    return p;
}

void expectSimilar(const SimilarPair& p, const char* clock, bool event) {
    static const double noise = test::displacementNoise();
    const double k = kLengthScale;
    ASSERT_TRUE(p.base.completed) << p.base.message;
    ASSERT_TRUE(p.small.completed) << p.small.message;
    ASSERT_GE(p.baseFailures.size(), 5u) << "the scene must break bonds to test anything";
    ASSERT_EQ(p.base.samples.size(), p.small.samples.size());
    double worst = 0.0;
    for (std::size_t s = 0; s < p.base.samples.size(); ++s) {
        const ConvergenceSample& a = p.base.samples[s];
        const ConvergenceSample& b = p.small.samples[s];
        EXPECT_DOUBLE_EQ(a.time, b.time) << "sample " << s;
        EXPECT_NEAR(b.convergence / k, a.convergence, noise) << "sample " << s;
        EXPECT_NEAR(b.platenForce / (k * k), a.platenForce, 1e-3 * a.platenForce) << "sample " << s;
        worst = std::max(worst, std::abs(b.convergence / k - a.convergence));
    }
    // The unscaled displacement is k times larger: comparing without the factor would fail.
    EXPECT_GT(p.base.samples.back().convergence * (1.0 - k), 10.0 * noise);
    ASSERT_EQ(p.baseFailures.size(), p.smallFailures.size());
    // The first failure from the t = 0 equilibrium: corrosion only, the same to round-off.
    const engine::BondFailure& a0 = p.baseFailures.front();
    const engine::BondFailure& b0 = p.smallFailures.front();
    EXPECT_EQ(a0.bond, b0.bond);
    EXPECT_NEAR(b0.time, a0.time, kRoundOff * a0.time);
    // The event clock records the corroded diameter at the root; the stepped clock breaks a
    // bond inside a relaxation, whose path carries the equilibrium noise.
    if (event) {
        EXPECT_NEAR(b0.radius / k, a0.radius, kRoundOff * a0.initialRadius);
    }
    const double worstTime = test::worstFailureTimeDifference(p.baseFailures, p.smallFailures);
    if (event) {
        EXPECT_LT(worstTime, kEventFailureTime);
    }
    std::printf(
        "%s clock, lengths x %g, forces x %g, beta1 x %g: %zu failures, first failure "
        "time %.3g (relative), worst convergence difference %.3g of the servo "
        "resolution, worst failure-time difference %.3g (relative)\n",
        clock, k, k * k, k, p.baseFailures.size(), std::abs(b0.time - a0.time) / a0.time,
        worst / noise, worstTime);
}

TEST(GeometricSimilarity, EventClockScaledSceneWithScaledBeta1IsTheSameRunScaled) {
    expectSimilar(runSimilarPair(test::eventSettings(0.1), kLengthScale), "event", true);
}

TEST(GeometricSimilarity, SteppedClockScaledSceneWithScaledBeta1IsTheSameRunScaled) {
    expectSimilar(runSimilarPair(test::steppedSettings(0.0), kLengthScale), "stepped automatic",
                  false);
}

TEST(GeometricSimilarity, WithoutScalingBeta1TheSmallerSceneAgesFaster) {
    // The absolute law (beta1 unchanged) takes the same m/s from bonds k times thinner: every
    // corroding bond lives about k times shorter, so the smaller scene has broken more bonds
    // by the first output time. This is why the core's beta1 cannot be carried unscaled.
    const SimilarPair p = runSimilarPair(test::eventSettings(0.1), 1.0);
    ASSERT_TRUE(p.small.completed) << p.small.message;
    ASSERT_GE(p.base.samples.size(), 2u);
    EXPECT_GT(p.small.samples[1].failures, p.base.samples[1].failures + 5);
    ASSERT_FALSE(p.smallFailures.empty());
    EXPECT_LT(p.smallFailures.front().time, 0.1 * p.baseFailures.front().time);
}

}  // namespace
}  // namespace agedem::corrosion
