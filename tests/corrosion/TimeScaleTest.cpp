// The beta1 time-scale identity (docs/calibration.md, "The time-scale identity"): mechanics is
// quasi-static and rate-independent, so physical time enters a run only through Eq. 1, and there
// only as beta1 t (docs/physics.md, "Corrosion law"). A run with k beta1 is the same run on a
// time axis divided by k, for both clocks: the stepped clock's automatic step is a fraction of a
// time to failure (it scales with 1/beta1), the event clock integrates dD/dt = -beta1 f(D) whose
// CVODE step sequence, error test and root tolerance are all relative in time.
//
// What "the same" means numerically, measured here:
// * The corrosion part alone is the same to round-off: log(k beta1) != log(k) + log(beta1) in
//   floating point, so rates, steps and root times differ in their last bits, and the first
//   failure from the t = 0 equilibrium (CVODE only, no relaxation yet) agrees to kRoundOff.
// * After the first relaxation the runs are the same within the equilibrium criterion, not to
//   round-off: damped relaxation amplifies a last-bit difference (Cundall damping switches with
//   the sign of each velocity, the servo stops anywhere within its force tolerance), so two
//   equilibria reached from states a few ulps apart differ by up to the servo's displacement
//   resolution (ClockFixtures.hpp, displacementNoise()). Tightening the relaxation ratio does
//   not shrink that (the servo tolerance sets it). A bit-identical identity would need the clocks
//   to run on the scaled time beta1 t internally with a power-of-two k; the calibration only
//   needs the curves equal within the equilibrium noise.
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
/// Relative tolerance of the pure corrosion part (first failure time) and of the output times:
/// round-off accumulated over a CVODE integration (1e-16 per operation over ~1e5 operations),
/// far below the integrator's rtol (1e-8 here).
constexpr double kRoundOff = 1e-9;
/// Event clock failure times after relaxations: the equilibria they start from differ within
/// the equilibrium criterion, which moves a failure by far less than this fraction.
constexpr double kEventFailureTime = 0.01;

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

void expectSameRunOnScaledAxis(const Pair& p, const char* clock, bool event,
                               double failureWindow = 0.0) {
    static const double noise = test::displacementNoise();
    ASSERT_TRUE(p.base.completed) << p.base.message;
    ASSERT_TRUE(p.fast.completed) << p.fast.message;
    ASSERT_EQ(p.base.samples.size(), p.fast.samples.size());
    ASSERT_GE(p.base.samples.back().failures, 5u) << "the scene must break bonds to test anything";
    double worst = 0.0;
    for (std::size_t k = 0; k < p.base.samples.size(); ++k) {
        const ConvergenceSample& a = p.base.samples[k];
        const ConvergenceSample& b = p.fast.samples[k];
        EXPECT_NEAR(b.time * kScale, a.time, kRoundOff * a.time) << "sample " << k;
        EXPECT_NEAR(a.convergence, b.convergence, noise) << "sample " << k;
        worst = std::max(worst, std::abs(a.convergence - b.convergence));
    }
    // Without the time rescale the curves would be far apart: the test can tell.
    EXPECT_GT(p.base.samples.back().convergence - p.base.samples[1].convergence, 10.0 * noise);
    ASSERT_FALSE(p.baseFailures.empty());
    ASSERT_EQ(p.baseFailures.size(), p.fastFailures.size());
    // The first failure from the t = 0 equilibrium: corrosion only, the same to round-off.
    const double t0 = p.baseFailures[0].time, t0fast = p.fastFailures[0].time * kScale;
    EXPECT_EQ(p.baseFailures[0].bond, p.fastFailures[0].bond);
    EXPECT_NEAR(t0fast, t0, kRoundOff * t0);
    const double worstTime =
        test::worstFailureTimeDifference(p.baseFailures, p.fastFailures, kScale);
    if (event) {
        // A failure within round-off of a window's end may fall on either side of it, and is
        // then removed (and its cascade found) one window apart.
        EXPECT_LT(worstTime, std::max(kEventFailureTime, failureWindow));
    }
    std::printf(
        "%s clock, beta1 x %g on t / %g: %zu failures, first failure time %.3g "
        "(relative), worst convergence difference %.3g of the servo resolution, worst "
        "failure-time difference %.3g (relative)\n",
        clock, kScale, kScale, p.baseFailures.size(), std::abs(t0fast - t0) / t0, worst / noise,
        worstTime);
}

TEST(TimeScale, EventClockWithTenTimesBeta1IsTheSameRunOnATimeAxisDividedByTen) {
    expectSameRunOnScaledAxis(runPair(test::eventSettings(0.1)), "event", true);
}

TEST(TimeScale, EventClockWithAFailureWindowIsStillTheSameRunOnTheScaledAxis) {
    // The window is relative to t (docs/physics.md, "Failure windows"), so it scales with it.
    ClockSettings s = test::eventSettings(0.1);
    s.event.failureWindow = 0.05;
    expectSameRunOnScaledAxis(runPair(s), "event, failure window 0.05", true,
                              s.event.failureWindow);
}

TEST(TimeScale, SteppedClockWithTenTimesBeta1IsTheSameRunOnATimeAxisDividedByTen) {
    // Stepped failure times are quantised to the steps: a failure on the edge of a step may be
    // found one step later, so only the curves and the failure counts are compared.
    expectSameRunOnScaledAxis(runPair(test::steppedSettings(0.0)), "stepped automatic", false);
    expectSameRunOnScaledAxis(runPair(test::steppedSettings(50.0)), "stepped fixed", false);
}

}  // namespace
}  // namespace agedem::corrosion
