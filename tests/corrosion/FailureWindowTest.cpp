// Failure windows of the event clock (docs/physics.md, "Failure windows"): failures within
// t (1 + w) of a first one share one relaxation. The knob must cost relaxations and nothing
// else when w -> 0: the curve approaches the run relaxed at every failure (w = 0, where the
// window code is never entered) and no failure is lost. On this block the trigger, not the
// failures, sets most relaxations, so the saving in cycles is small; the paper-scale disks are
// where it counts (README).
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace agedem::corrosion {
namespace {

using test::ClockScene;

struct WindowRun {
    double window = 0.0;
    ClockReport report;
    std::vector<engine::BondFailure> failures;
};

WindowRun runWithWindow(double w) {
    ClockScene c;
    c.settings = test::eventSettings(0.1);
    c.settings.event.failureWindow = w;
    WindowRun r;
    r.window = w;
    engine::Simulation sim = ClockScene::block();
    r.report = runClock(sim, c.law, c.settings);
    r.failures = sim.failures();
    return r;
}

TEST(FailureWindow, RelaxesLessOftenAndStaysWithinTheEquilibriumResolution) {
    const WindowRun ref = runWithWindow(0.0);
    ASSERT_TRUE(ref.report.completed) << ref.report.message;
    ASSERT_GE(ref.report.relaxationsAfterFailure, 10u)
        << "the scene must relax after many failures for a window to save any";
    const std::vector<double> windows{0.3, 0.1, 0.03, 0.01, 0.001};
    std::vector<WindowRun> runs;
    for (double w : windows) runs.push_back(runWithWindow(w));
    // Two equilibria of the same state differ by up to the servo's displacement resolution, so
    // that is what "the same curve" can mean here (TimeScaleTest.cpp).
    const double noise =
        test::displacementNoise() / std::abs(ref.report.samples.back().convergence);
    std::printf("servo resolution %.3e of the final convergence\n", noise);
    std::printf("%-8s %9s %10s %8s %10s\n", "window", "failures", "relax/fail", "cycles",
                "curve err");
    std::printf("%-8g %9zu %10zu %8ld %10s\n", 0.0, ref.failures.size(),
                ref.report.relaxationsAfterFailure, ref.report.relaxCycles, "-");
    std::vector<double> errors;
    for (const WindowRun& r : runs) {
        ASSERT_TRUE(r.report.completed) << r.window << ": " << r.report.message;
        errors.push_back(test::curveError(r.report, ref.report));
        std::printf("%-8g %9zu %10zu %8ld %10.3e\n", r.window, r.failures.size(),
                    r.report.relaxationsAfterFailure, r.report.relaxCycles, errors.back());
    }
    // Fewer relaxations the wider the window, and the widest saves most of them.
    for (std::size_t k = 1; k < runs.size(); ++k)
        EXPECT_LE(runs[k - 1].report.relaxationsAfterFailure,
                  runs[k].report.relaxationsAfterFailure)
            << runs[k - 1].window << " vs " << runs[k].window;
    EXPECT_LT(4 * runs.front().report.relaxationsAfterFailure, ref.report.relaxationsAfterFailure);
    for (std::size_t k = 0; k < runs.size(); ++k) {
        if (runs[k].window > 0.03) {
            // A window of a third of the elapsed time still finds the failures (a wider path
            // may break one more at the end) and moves the curve by a few resolutions at most.
            EXPECT_LE(runs[k].failures.size(), ref.failures.size() + 1) << runs[k].window;
            EXPECT_GE(runs[k].failures.size(), ref.failures.size()) << runs[k].window;
            EXPECT_LT(errors[k], 3.0 * noise) << runs[k].window;
        } else {
            // Windows of a few percent: the same failures, and a curve within about one
            // resolution of the reference; a window of 0.1 % within it.
            EXPECT_EQ(runs[k].failures.size(), ref.failures.size()) << runs[k].window;
            EXPECT_LT(errors[k], (runs[k].window > 0.001 ? 1.5 : 1.0) * noise) << runs[k].window;
        }
    }
    // The widest window is the farthest: the error grows with it.
    EXPECT_GT(errors.front(), errors.back());
}

}  // namespace
}  // namespace agedem::corrosion
