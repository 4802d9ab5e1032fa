// ClockSettings::stopConvergence (docs/calibration.md, "Stopping a trial"): a run ends at the
// first equilibrium whose convergence passes the stop, with that equilibrium as its last sample.
// A calibration relies on two properties, tested on both clocks: the stopped run is the
// unstopped run up to the stop (the same samples, bit for bit, since nothing else changes), and
// it ends at the first equilibrium past the stop, not later.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

namespace agedem::corrosion {
namespace {

using test::ClockScene;

void expectStopsAtFirstEquilibriumPast(const ClockSettings& settings) {
    ClockScene c;
    engine::Simulation full = ClockScene::block();
    const ClockReport all = runClock(full, c.law, settings);
    ASSERT_TRUE(all.completed) << all.message;
    ASSERT_FALSE(all.stoppedAtConvergence);
    ASSERT_GE(all.samples.size(), 6u);
    // Stop half way up the curve after its first output sample: samples below the stop must
    // be kept, the rest cut.
    const double first = all.samples[1].convergence, final = all.samples.back().convergence;
    ASSERT_GT(final, first) << "the curve must rise past its first sample";
    const double stop = first + 0.5 * (final - first);

    ClockSettings stopped = settings;
    stopped.stopConvergence = stop;
    engine::Simulation sim = ClockScene::block();
    const ClockReport part = runClock(sim, c.law, stopped);
    EXPECT_TRUE(part.completed) << part.message;
    EXPECT_TRUE(part.stoppedAtConvergence);
    EXPECT_NE(part.message.find("passed the stop"), std::string::npos) << part.message;
    ASSERT_GE(part.samples.size(), 2u);
    ASSERT_LT(part.samples.size(), all.samples.size());

    // Every sample but the last is the full run's output sample, bit for bit, and below the stop.
    for (std::size_t k = 0; k + 1 < part.samples.size(); ++k) {
        EXPECT_EQ(part.samples[k].time, all.samples[k].time) << "sample " << k;
        EXPECT_EQ(part.samples[k].convergence, all.samples[k].convergence) << "sample " << k;
        EXPECT_LE(part.samples[k].convergence, stop) << "sample " << k;
    }
    // The last sample is past the stop, at or before the full run's next output time, and no
    // further than the full curve at that time (monotone creep): the run ended at the first
    // equilibrium past the stop, not later.
    const ConvergenceSample& last = part.samples.back();
    const ConvergenceSample& next = all.samples[part.samples.size() - 1];
    EXPECT_GT(last.convergence, stop);
    EXPECT_GT(last.time, part.samples[part.samples.size() - 2].time);
    EXPECT_LE(last.time, next.time);
    EXPECT_LE(last.convergence, next.convergence * (1.0 + 1e-12) + test::displacementNoise());
    EXPECT_LT(part.relaxations, all.relaxations);
}

TEST(StopConvergence, EventClockEndsAtTheFirstEquilibriumPastTheStop) {
    expectStopsAtFirstEquilibriumPast(test::eventSettings(0.1));
}

TEST(StopConvergence, SteppedClockEndsAtTheFirstEquilibriumPastTheStop) {
    expectStopsAtFirstEquilibriumPast(test::steppedSettings(50.0));
}

TEST(StopConvergence, ANegativeStopIsRejectedNamingTheKey) {
    ClockScene c;
    ClockSettings s = c.settings;
    s.stopConvergence = -1e-9;
    engine::Simulation sim = ClockScene::block();
    try {
        runClock(sim, c.law, s);
        FAIL() << "a negative stop convergence must be rejected";
    } catch (const engine::ParameterError& e) {
        EXPECT_NE(std::string(e.what()).find("stopConvergence"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace agedem::corrosion
