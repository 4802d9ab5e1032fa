// Checkpoints of both clocks (docs/checkpoints.md): a run that checkpoints at every clean point,
// resumed from a middle checkpoint (simulation and loop state through their binary records),
// ends with the samples, failures, counters and state hash of the uninterrupted run.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace agedem::corrosion {
namespace {

struct Checkpoint {
    std::string sim, clock;  // the two binary records
    double time = 0.0;
};

struct Run {
    ClockReport report;
    std::vector<engine::BondFailure> failures;
    std::uint64_t hash = 0;
};

Run finish(const engine::Simulation& sim, ClockReport report) {
    return {std::move(report), sim.failures(), sim.stateHash()};
}

void expectSameRun(const Run& a, const Run& b) {
    EXPECT_EQ(a.hash, b.hash);
    EXPECT_EQ(a.report.completed, b.report.completed);
    EXPECT_EQ(a.report.message, b.report.message);
    ASSERT_EQ(a.report.samples.size(), b.report.samples.size());
    for (std::size_t k = 0; k < a.report.samples.size(); ++k) {
        const ConvergenceSample &s = a.report.samples[k], &t = b.report.samples[k];
        EXPECT_EQ(s.time, t.time) << k;
        EXPECT_EQ(s.convergence, t.convergence) << k;
        EXPECT_EQ(s.platenForce, t.platenForce) << k;
        EXPECT_EQ(s.failures, t.failures) << k;
        EXPECT_EQ(s.activeBonds, t.activeBonds) << k;
    }
    ASSERT_EQ(a.failures.size(), b.failures.size());
    for (std::size_t k = 0; k < a.failures.size(); ++k) {
        EXPECT_EQ(a.failures[k].bond, b.failures[k].bond) << k;
        EXPECT_EQ(a.failures[k].time, b.failures[k].time) << k;
        EXPECT_EQ(a.failures[k].cause, b.failures[k].cause) << k;
        EXPECT_EQ(a.failures[k].sigma, b.failures[k].sigma) << k;
    }
    EXPECT_EQ(a.report.failures, b.report.failures);
    EXPECT_EQ(a.report.loadApplicationFailures, b.report.loadApplicationFailures);
    EXPECT_EQ(a.report.relaxations, b.report.relaxations);
    EXPECT_EQ(a.report.relaxationsAfterFailure, b.report.relaxationsAfterFailure);
    EXPECT_EQ(a.report.relaxationsAtTrigger, b.report.relaxationsAtTrigger);
    EXPECT_EQ(a.report.relaxationsAtOutput, b.report.relaxationsAtOutput);
    EXPECT_EQ(a.report.relaxCycles, b.report.relaxCycles);
    EXPECT_EQ(a.report.steps, b.report.steps);
    EXPECT_EQ(a.report.worstServoError, b.report.worstServoError);
    EXPECT_EQ(a.report.integrator.steps, b.report.integrator.steps);
    EXPECT_EQ(a.report.integrator.rhsEvals, b.report.integrator.rhsEvals);
    EXPECT_EQ(a.report.integrator.rootEvals, b.report.integrator.rootEvals);
    EXPECT_EQ(a.report.integrator.reinits, b.report.integrator.reinits);
}

/// Runs `settings` on the clock scene, checkpointing at every clean point; then resumes from the
/// middle checkpoint and from the first and the last, each compared with the full run.
void checkResume(ClockSettings settings, const CorrosionLaw& law) {
    std::vector<Checkpoint> checkpoints;
    settings.checkpoint.everyCleanPoints = 1;
    settings.checkpoint.write = [&](const engine::Simulation& sim, const ClockResumeState& s) {
        std::ostringstream a, b;
        sim.saveState(a);
        s.save(b);
        checkpoints.push_back({a.str(), b.str(), s.time});
    };
    std::size_t progressCalls = 0;
    std::vector<std::pair<double, double>> progressConvergence;  // (time, convergence)
    settings.progress = [&](const ClockProgress& p) {
        EXPECT_LE(p.time, p.endTime);
        EXPECT_EQ(p.stopConvergence, settings.stopConvergence);
        progressConvergence.emplace_back(p.time, p.convergence);
        ++progressCalls;
    };
    engine::Simulation sim = test::ClockScene::block();
    const Run full = finish(sim, runClock(sim, law, settings));
    // A clean point at an output time follows that sample's equilibrium: same convergence.
    std::size_t atSamples = 0;
    for (const auto& [t, c] : progressConvergence)
        for (const ConvergenceSample& s : full.report.samples)
            if (s.time == t) {
                EXPECT_EQ(c, s.convergence) << "at t = " << t;
                ++atSamples;
            }
    EXPECT_GE(atSamples, 2u);  // the t = 0 equilibrium and at least one output time
    ASSERT_TRUE(full.report.completed) << full.report.message;
    ASSERT_GE(checkpoints.size(), 3u);
    EXPECT_GT(full.failures.size(), 0u);
    EXPECT_EQ(progressCalls, checkpoints.size());

    // Checkpointing itself changes nothing.
    ClockSettings plain = settings;
    plain.checkpoint = {};
    plain.progress = {};
    engine::Simulation sim2 = test::ClockScene::block();
    expectSameRun(full, finish(sim2, runClock(sim2, law, plain)));

    for (const std::size_t k : {checkpoints.size() / 2, std::size_t{0}, checkpoints.size() - 1}) {
        SCOPED_TRACE("resumed from checkpoint " + std::to_string(k) + " of " +
                     std::to_string(checkpoints.size()) +
                     " at t = " + std::to_string(checkpoints[k].time));
        std::istringstream a(checkpoints[k].sim), b(checkpoints[k].clock);
        engine::Simulation restored = engine::Simulation::loadState(a);
        const ClockResumeState state = ClockResumeState::load(b);
        // A resumed run that checkpoints too writes the remaining ones, byte for byte.
        std::vector<Checkpoint> later;
        ClockSettings again = settings;
        again.checkpoint.write = [&](const engine::Simulation& s, const ClockResumeState& c) {
            std::ostringstream x, y;
            s.saveState(x);
            c.save(y);
            later.push_back({x.str(), y.str(), c.time});
        };
        expectSameRun(full, finish(restored, resumeClock(restored, law, again, state)));
        ASSERT_EQ(later.size(), checkpoints.size() - k - 1);
        for (std::size_t m = 0; m < later.size(); ++m) {
            EXPECT_EQ(later[m].sim, checkpoints[k + 1 + m].sim) << m;
            EXPECT_EQ(later[m].time, checkpoints[k + 1 + m].time) << m;
        }
    }
}

TEST(ClockCheckpoint, EventClockLearnedRedistributionResumesBitForBit) {
    test::ClockScene scene;
    scene.settings.kind = ClockKind::Event;
    scene.settings.event.loadModel = LoadModelKind::LearnedRedistribution;
    checkResume(scene.settings, scene.law);
}

TEST(ClockCheckpoint, EventClockFrozenDeformationResumesBitForBit) {
    test::ClockScene scene;
    scene.settings.kind = ClockKind::Event;
    scene.settings.event.loadModel = LoadModelKind::FrozenDeformation;
    checkResume(scene.settings, scene.law);
}

TEST(ClockCheckpoint, SteppedClockResumesBitForBit) {
    test::ClockScene scene;
    scene.settings.kind = ClockKind::Stepped;
    // Half the scene's run: the stepped clock takes many more clean points than the event clock.
    scene.settings.endTime = 500.0;
    scene.settings.outputTimes = {100.0, 200.0, 300.0, 400.0, 500.0};
    checkResume(scene.settings, scene.law);
}

TEST(ClockCheckpoint, RefusesOtherSettingsAndBadRecords) {
    test::ClockScene scene;
    std::string simRecord, clockRecord;
    scene.settings.checkpoint.everyCleanPoints = 3;
    scene.settings.checkpoint.write = [&](const engine::Simulation& sim,
                                          const ClockResumeState& s) {
        if (!clockRecord.empty()) return;
        std::ostringstream a, b;
        sim.saveState(a);
        s.save(b);
        simRecord = a.str();
        clockRecord = b.str();
    };
    scene.settings.endTime = 300.0;
    scene.settings.outputTimes = {100.0, 200.0, 300.0};
    engine::Simulation sim = test::ClockScene::block();
    runClock(sim, scene.law, scene.settings);
    ASSERT_FALSE(clockRecord.empty());

    std::istringstream a(simRecord), b(clockRecord);
    engine::Simulation restored = engine::Simulation::loadState(a);
    const ClockResumeState state = ClockResumeState::load(b);
    ClockSettings other = scene.settings;
    other.endTime = 400.0;
    other.outputTimes.push_back(400.0);
    EXPECT_THROW(resumeClock(restored, scene.law, other, state), engine::ParameterError);
    other = scene.settings;
    other.kind = ClockKind::Stepped;
    EXPECT_THROW(resumeClock(restored, scene.law, other, state), engine::ParameterError);

    std::istringstream truncated(clockRecord.substr(0, clockRecord.size() - 5));
    EXPECT_THROW(ClockResumeState::load(truncated), engine::ParameterError);
    std::istringstream foreign(simRecord);
    EXPECT_THROW(ClockResumeState::load(foreign), engine::ParameterError);
}

}  // namespace
}  // namespace agedem::corrosion
