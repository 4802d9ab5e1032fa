// The beta1 time-scale identity (docs/calibration.md, "The time-scale identity"): mechanics is
// quasi-static and rate-independent, so physical time enters a run only through Eq. 1, and there
// only as beta1 t (docs/physics.md, "Corrosion law"). A run with k beta1 is the same run on a
// time axis divided by k, for both clocks: the stepped clock's automatic step is a fraction of a
// time to failure (it scales with 1/beta1), the event clock integrates dD/dt = -beta1 f(D) whose
// CVODE step sequence, error test and root tolerance are all relative in time.
//
// Equal "to round-off", not bit for bit: log(k beta1) != log(k) + log(beta1) in floating point,
// so every rate, step and root time differs in its last bits. Those differences stay at the
// level of the relative error of a double per operation (a few 1e-16) times the number of
// operations that accumulate it; a different accept/reject decision of CVODE on a knife edge
// would instead show up at the level of the CVODE tolerance (rtol), which is why the tolerance
// below is far above round-off yet far below rtol. Failures must be the same bonds in the same
// order: a round-off perturbation cannot reorder failures that are not simultaneous.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace agedem::corrosion {
namespace {

using test::ClockScene;

constexpr double kScale = 10.0;
/// Relative tolerance on samples and failure times: round-off accumulated over a run (1e-16 per
/// operation over ~1e4 operations), far below the event clock's rtol (1e-8 here).
constexpr double kRoundOff = 1e-10;

ClockSettings onScaledAxis(ClockSettings s, double k) {
    s.endTime /= k;
    for (double& t : s.outputTimes) t /= k;
    s.stepped.fixedStep /= k;
    return s;
}

struct Pair {
    ClockReport base, fast;
    std::vector<engine::BondFailure> baseFailures, fastFailures;
};

Pair runPair(const ClockSettings& settings) {
    ClockScene c;
    Pair p;
    {
        engine::Simulation sim = ClockScene::block();
        p.base = runClock(sim, c.law, settings);
        p.baseFailures = sim.failures();
    }
    CorrosionLaw fast = c.law;
    fast.beta1 *= kScale;
    engine::Simulation sim = ClockScene::block();
    p.fast = runClock(sim, fast, onScaledAxis(settings, kScale));
    p.fastFailures = sim.failures();
    return p;
}

void expectSameRunOnScaledAxis(const Pair& p, const char* clock) {
    ASSERT_TRUE(p.base.completed) << p.base.message;
    ASSERT_TRUE(p.fast.completed) << p.fast.message;
    ASSERT_EQ(p.base.samples.size(), p.fast.samples.size());
    ASSERT_GE(p.base.samples.back().failures, 5u) << "the scene must break bonds to test anything";
    const double scale = std::abs(p.base.samples.back().convergence);
    double worst = 0.0;
    for (std::size_t k = 0; k < p.base.samples.size(); ++k) {
        const ConvergenceSample& a = p.base.samples[k];
        const ConvergenceSample& b = p.fast.samples[k];
        EXPECT_NEAR(b.time * kScale, a.time, kRoundOff * a.time) << "sample " << k;
        EXPECT_EQ(a.failures, b.failures) << "sample " << k;
        EXPECT_EQ(a.activeBonds, b.activeBonds) << "sample " << k;
        EXPECT_NEAR(a.convergence, b.convergence, kRoundOff * scale) << "sample " << k;
        worst = std::max(worst, std::abs(a.convergence - b.convergence) / scale);
    }
    EXPECT_EQ(p.base.relaxations, p.fast.relaxations);
    ASSERT_EQ(p.baseFailures.size(), p.fastFailures.size());
    double worstTime = 0.0;
    for (std::size_t k = 0; k < p.baseFailures.size(); ++k) {
        EXPECT_EQ(p.baseFailures[k].bond, p.fastFailures[k].bond) << "failure " << k;
        const double ta = p.baseFailures[k].time, tb = p.fastFailures[k].time * kScale;
        EXPECT_NEAR(ta, tb, kRoundOff * std::max(ta, 1.0)) << "failure " << k;
        if (ta > 0.0) worstTime = std::max(worstTime, std::abs(ta - tb) / ta);
    }
    std::printf("%s clock, beta1 x %g on t / %g: %zu failures, worst convergence difference "
                "%.3g of conv(T), worst failure-time difference %.3g (relative)\n",
                clock, kScale, kScale, p.baseFailures.size(), worst, worstTime);
}

TEST(TimeScale, EventClockWithTenTimesBeta1IsTheSameRunOnATimeAxisDividedByTen) {
    expectSameRunOnScaledAxis(runPair(test::eventSettings(0.1)), "event");
}

TEST(TimeScale, SteppedClockWithTenTimesBeta1IsTheSameRunOnATimeAxisDividedByTen) {
    expectSameRunOnScaledAxis(runPair(test::steppedSettings(0.0)), "stepped automatic");
    expectSameRunOnScaledAxis(runPair(test::steppedSettings(50.0)), "stepped fixed");
}

}  // namespace
}  // namespace agedem::corrosion
