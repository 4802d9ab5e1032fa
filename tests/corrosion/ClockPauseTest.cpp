// ClockSettings::pauseAfterSample (docs/calibration.md, "Covering a beta1"): a run pauses at
// the first clean point after an output sample at or beyond the pause time, with a checkpoint
// there, and is not completed. A calibration relies on three properties, tested on both clocks:
// the paused run is the uninterrupted run up to the pause (its samples bit for bit, no sample
// more than the pause needs); resumed from its checkpoint it ends as the uninterrupted run; and
// a resumed run that is asked to pause where it already stands stops at once, writing nothing.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace agedem::corrosion {
namespace {

struct Written {
    std::string sim, clock;  // the two binary records of the last checkpoint
    int count = 0;
};

/// Checkpoints only where the clock pauses (an interval no run reaches).
void checkpointOnlyAtPause(ClockSettings& s, Written& w) {
    s.checkpoint.everyCleanPoints = 0;
    s.checkpoint.wallInterval = std::numeric_limits<double>::infinity();
    s.checkpoint.write = [&w](const engine::Simulation& sim, const ClockResumeState& state) {
        std::ostringstream a, b;
        sim.saveState(a);
        state.save(b);
        w.sim = a.str();
        w.clock = b.str();
        ++w.count;
    };
}

void expectSameSamples(const std::vector<ConvergenceSample>& part,
                       const std::vector<ConvergenceSample>& all, std::size_t n) {
    ASSERT_LE(n, all.size());
    ASSERT_EQ(part.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
        EXPECT_EQ(part[k].time, all[k].time) << k;
        EXPECT_EQ(part[k].convergence, all[k].convergence) << k;
        EXPECT_EQ(part[k].failures, all[k].failures) << k;
        EXPECT_EQ(part[k].activeBonds, all[k].activeBonds) << k;
    }
}

void expectPausesAndResumes(const ClockSettings& settings) {
    test::ClockScene c;
    engine::Simulation fullSim = test::ClockScene::block();
    const ClockReport full = runClock(fullSim, c.law, settings);
    ASSERT_TRUE(full.completed) << full.message;
    EXPECT_FALSE(full.paused);
    ASSERT_GE(full.samples.size(), 5u);
    ASSERT_GT(fullSim.failures().size(), 0u);
    const std::size_t m = full.samples.size() / 2;  // a sample in the middle of the curve

    // Between two samples: the run goes on to the next one, so that the pause time is covered.
    for (const double pause :
         {full.samples[m].time, 0.5 * (full.samples[m].time + full.samples[m + 1].time)}) {
        SCOPED_TRACE("pause after t = " + std::to_string(pause) + " s");
        const std::size_t expected = pause == full.samples[m].time ? m + 1 : m + 2;
        ClockSettings s = settings;
        s.pauseAfterSample = pause;
        Written w;
        checkpointOnlyAtPause(s, w);
        engine::Simulation sim = test::ClockScene::block();
        const ClockReport part = runClock(sim, c.law, s);
        EXPECT_TRUE(part.paused);
        EXPECT_FALSE(part.completed);
        EXPECT_NE(part.message.find("paused"), std::string::npos) << part.message;
        expectSameSamples(part.samples, full.samples, expected);
        EXPECT_GE(part.samples.back().time, pause);
        EXPECT_LT(part.relaxations, full.relaxations);
        ASSERT_EQ(w.count, 1) << "one checkpoint, at the pause";

        // Resumed without a pause: the uninterrupted run, bit for bit.
        {
            std::istringstream a(w.sim), b(w.clock);
            engine::Simulation restored = engine::Simulation::loadState(a);
            const ClockResumeState state = ClockResumeState::load(b);
            ClockSettings on = settings;
            const ClockReport rest = resumeClock(restored, c.law, on, state);
            EXPECT_TRUE(rest.completed) << rest.message;
            EXPECT_FALSE(rest.paused);
            expectSameSamples(rest.samples, full.samples, full.samples.size());
            EXPECT_EQ(rest.relaxations, full.relaxations);
            EXPECT_EQ(restored.stateHash(), fullSim.stateHash());
            EXPECT_EQ(restored.failures().size(), fullSim.failures().size());
        }
        // Resumed with the same pause: it stands there already, so it stops at once and
        // leaves the checkpoint as it was.
        {
            std::istringstream a(w.sim), b(w.clock);
            engine::Simulation restored = engine::Simulation::loadState(a);
            const ClockResumeState state = ClockResumeState::load(b);
            ClockSettings same = s;
            Written again;
            checkpointOnlyAtPause(same, again);
            const ClockReport still = resumeClock(restored, c.law, same, state);
            EXPECT_TRUE(still.paused);
            expectSameSamples(still.samples, full.samples, expected);
            EXPECT_EQ(again.count, 0);
            EXPECT_EQ(still.relaxations, part.relaxations);
        }
    }

    // A pause past the end changes nothing.
    ClockSettings late = settings;
    late.pauseAfterSample = 2.0 * settings.endTime;
    engine::Simulation sim = test::ClockScene::block();
    const ClockReport whole = runClock(sim, c.law, late);
    EXPECT_TRUE(whole.completed) << whole.message;
    EXPECT_FALSE(whole.paused);
    expectSameSamples(whole.samples, full.samples, full.samples.size());
    EXPECT_EQ(sim.stateHash(), fullSim.stateHash());
}

TEST(ClockPause, EventClockPausesAfterTheSampleAskedForAndResumesToTheWholeRun) {
    test::ClockScene scene;
    scene.settings.kind = ClockKind::Event;
    expectPausesAndResumes(scene.settings);
}

TEST(ClockPause, SteppedClockPausesAfterTheSampleAskedForAndResumesToTheWholeRun) {
    test::ClockScene scene;
    scene.settings.kind = ClockKind::Stepped;
    // A shorter run than the event clock's: the stepped clock relaxes after every step.
    scene.settings.endTime = 250.0;
    scene.settings.outputTimes = {50.0, 100.0, 150.0, 200.0, 250.0};
    expectPausesAndResumes(scene.settings);
}

TEST(ClockPause, ANegativeOrInfinitePauseIsRefusedNamingTheKey) {
    for (const double bad : {-1.0, std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()}) {
        ClockSettings s = test::ClockScene().settings;
        s.pauseAfterSample = bad;
        try {
            s.validate();
            ADD_FAILURE() << "accepted " << bad;
        } catch (const engine::ParameterError& e) {
            EXPECT_NE(std::string(e.what()).find("clock.pauseAfterSample"), std::string::npos)
                << e.what();
        }
    }
}

}  // namespace
}  // namespace agedem::corrosion
