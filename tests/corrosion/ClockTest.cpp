// The stepped (docs/physics.md, "PSC step control") and event (docs/physics.md, "Event clock")
// clocks on a small bonded block under a servo platen.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace agedem::corrosion {
namespace {

using test::ClockScene;
using test::LadderRow;
using Case = ClockScene;  // the calibrated scene: see ClockFixtures.hpp
constexpr double kServoTolerance = ClockScene::kServoTolerance;

void expectSane(const ClockReport& r, const ClockSettings& s) {
    static const double noise = test::displacementNoise();
    ASSERT_TRUE(r.completed) << r.message;
    ASSERT_EQ(r.samples.size(), s.outputTimes.size() + 1);
    EXPECT_EQ(r.samples.front().time, 0.0);
    for (std::size_t k = 0; k < s.outputTimes.size(); ++k)
        EXPECT_EQ(r.samples[k + 1].time, s.outputTimes[k]);  // output times hit exactly
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
        EXPECT_TRUE(std::isfinite(r.samples[k].convergence));
        EXPECT_TRUE(std::isfinite(r.samples[k].platenForce));
        if (k > 0) {
            // Platens approach monotonically (within the servo noise).
            EXPECT_GE(r.samples[k].convergence, r.samples[k - 1].convergence - noise)
                << "sample " << k;
            EXPECT_GE(r.samples[k].failures, r.samples[k - 1].failures);
        }
    }
    EXPECT_GT(r.samples.back().convergence, -noise);
    EXPECT_LE(r.worstServoError, 2.0 * kServoTolerance);
    EXPECT_GT(r.relaxations, 0u);
}

TEST(Clock, EventClockConvergesMonotonicallyAndBreaksBonds) {
    const Case c;
    const ClockReport r = c.run();
    expectSane(r, c.settings);
    EXPECT_GE(r.samples.back().failures, 10u);  // corrosion failures after load application
    EXPECT_EQ(r.loadApplicationFailures, 0u);   // the scene is calibrated for none
    // Well above the servo noise.
    EXPECT_GT(r.samples.back().convergence, 100.0 * test::displacementNoise());
    EXPECT_EQ(r.failures, r.loadApplicationFailures + r.samples.back().failures);
    // The CVODE system holds the corroding bonds only: a session is (re)built at most once per
    // equilibrium, never inside an interval.
    EXPECT_GE(r.integrator.sessions, 1);
    EXPECT_LE(r.integrator.sessions, static_cast<long>(r.relaxations) + 1);
    std::printf(
        "event eps 0.1: %zu relaxations, %ld cycles, %zu failures, conv(T) = %.6e m, "
        "%.2f s\n",
        r.relaxations, r.relaxCycles, r.failures, r.samples.back().convergence, r.wallSeconds);
}

/// Every event-clock relaxation is charged to what called it: with the trigger off only
/// failures and outputs relax, one per output time, and the causes add up to the total.
TEST(Clock, RelaxationsAreChargedToTheirCause) {
    ClockScene c;
    c.settings = test::eventSettings(0.0);  // eps 0: no re-equilibration trigger
    const ClockReport off = c.run();
    ASSERT_TRUE(off.completed) << off.message;
    EXPECT_EQ(off.relaxationsAtTrigger, 0u);
    EXPECT_EQ(off.relaxationsAtOutput, c.settings.outputTimes.size());
    EXPECT_GT(off.relaxationsAfterFailure, 0u);
    EXPECT_EQ(off.relaxationsAfterFailure + off.relaxationsAtOutput, off.relaxations);
    c.settings = test::eventSettings(0.03);  // a tight trigger adds trigger relaxations
    const ClockReport tight = c.run();
    ASSERT_TRUE(tight.completed) << tight.message;
    EXPECT_GT(tight.relaxationsAtTrigger, 0u);
    EXPECT_EQ(tight.relaxationsAtOutput, c.settings.outputTimes.size());
    EXPECT_EQ(
        tight.relaxationsAfterFailure + tight.relaxationsAtTrigger + tight.relaxationsAtOutput,
        tight.relaxations);
}

TEST(Clock, SteppedClockFixedStepRuns) {
    Case c;
    c.settings.kind = ClockKind::Stepped;
    c.settings.stepped.automatic = false;
    c.settings.stepped.fixedStep = 100.0;
    const ClockReport r = c.run();
    expectSane(r, c.settings);
    EXPECT_EQ(r.steps, 10);  // 1000 s / 100 s
    EXPECT_GT(r.samples.back().failures, 0u);
    EXPECT_EQ(r.integrator.sessions, 0);
    std::printf("stepped dt 100: %zu relaxations, %zu failures, conv(T) = %.6e m, %.2f s\n",
                r.relaxations, r.failures, r.samples.back().convergence, r.wallSeconds);
}

TEST(Clock, SteppedClockAutomaticStepClipsToOutputTimes) {
    Case c;
    c.settings.kind = ClockKind::Stepped;
    c.settings.endTime = 300.0;
    c.settings.outputTimes = {100.0, 150.0, 300.0};
    const ClockReport r = c.run();
    expectSane(r, c.settings);
    EXPECT_GE(r.steps, 3);
    EXPECT_GT(r.samples.back().failures, 0u);
}

TEST(Clock, SteppedPscRelaxationCyclesWholeBlocksAndReachesTheSameEquilibria) {
    Case c;
    c.settings.kind = ClockKind::Stepped;  // PSC automatic step
    c.settings.stepped.relaxBlock = 0;     // agedem's relaxation
    const ClockReport agedemRelax = c.run();
    constexpr long kBlock = 200;
    c.settings.stepped.relaxBlock = kBlock;
    const ClockReport psc = c.run();
    expectSane(agedemRelax, c.settings);
    expectSane(psc, c.settings);
    // psc.fis: at least one block per step, whole blocks only.
    EXPECT_EQ(psc.relaxCycles % kBlock, 0);
    EXPECT_GE(psc.relaxCycles, kBlock * static_cast<long>(psc.relaxations));
    EXPECT_GT(psc.relaxCycles, agedemRelax.relaxCycles);
    // Same load application, same steps: the curves differ only by the relaxation residual.
    ASSERT_EQ(psc.samples.size(), agedemRelax.samples.size());
    EXPECT_EQ(psc.samples.front().convergence, agedemRelax.samples.front().convergence);
    const double error = test::curveError(psc, agedemRelax);
    std::printf("PSC 200-cycle blocks: %ld cycles against %ld; curve difference %.3e\n",
                psc.relaxCycles, agedemRelax.relaxCycles, error);
    EXPECT_LT(error, 0.02);  // same equilibria up to the residual of ratio 1e-4
}

TEST(Clock, SameSettingsGiveIdenticalSamples) {
    Case c;
    c.settings.endTime = 300.0;
    c.settings.outputTimes = {100.0, 200.0, 300.0};
    const ClockReport a = c.run(), b = c.run();
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
        EXPECT_EQ(a.samples[k].convergence, b.samples[k].convergence);
        EXPECT_EQ(a.samples[k].platenForce, b.samples[k].platenForce);
        EXPECT_EQ(a.samples[k].failures, b.samples[k].failures);
        EXPECT_EQ(a.samples[k].activeBonds, b.samples[k].activeBonds);
    }
    EXPECT_EQ(a.relaxCycles, b.relaxCycles);
    EXPECT_GT(a.samples.back().failures, 0u);
}

TEST(Clock, QuiescentWhenActivationStressExceedsAllStresses) {
    for (const ClockKind kind : {ClockKind::Event, ClockKind::Stepped}) {
        Case c;
        c.settings.kind = kind;
        c.law.activationStress = 1e12;
        const ClockReport r = c.run();
        ASSERT_TRUE(r.completed) << r.message;
        EXPECT_NE(r.message.find("quiescent"), std::string::npos) << r.message;
        EXPECT_EQ(r.samples.size(), c.settings.outputTimes.size() + 1);
        EXPECT_EQ(r.samples.back().failures, 0u);
        EXPECT_EQ(r.samples.back().time, 1000.0);
        EXPECT_EQ(r.integrator.sessions, 0);  // never built a CVODE session
        EXPECT_EQ(r.relaxations, 0u);
    }
}

/// Short form of tests/corrosion/validation/ClockConvergenceValidation.cpp: the issue's "both
/// clocks converge to the same convergence curve as their settings tighten", against the event
/// clock at eps = 0.01 (the validation ladder uses 0.003). Error = max over output times of
/// |conv - conv_ref| / conv_ref(T).
TEST(Clock, BothClocksConvergeToTheSameCurveAsSettingsTighten) {
    const double T = ClockScene().settings.endTime;
    ClockScene ref0;
    ref0.settings = test::eventSettings(0.01);
    const ClockReport ref = ref0.run();
    ASSERT_TRUE(ref.completed) << ref.message;
    const std::vector<LadderRow> event = {
        test::ladderRow("event eps 0.1", test::eventSettings(0.1), ref),
        test::ladderRow("event eps 0.03", test::eventSettings(0.03), ref)};
    const std::vector<LadderRow> fixed = {
        test::ladderRow("stepped dt T/10", test::steppedSettings(T / 10), ref),
        test::ladderRow("stepped dt T/40", test::steppedSettings(T / 40), ref),
        test::ladderRow("stepped dt T/160", test::steppedSettings(T / 160), ref)};
    const std::vector<LadderRow> automatic = {
        test::ladderRow("stepped auto 1/4", test::steppedSettings(0.0, 0.25), ref),
        test::ladderRow("stepped auto 1/16", test::steppedSettings(0.0, 0.0625), ref)};
    test::printLadder("event ladder (error vs event eps 0.01)", event);
    test::printLadder("stepped fixed ladder (error vs event eps 0.01)", fixed);
    test::printLadder("stepped automatic ladder (error vs event eps 0.01)", automatic);
    for (const auto* ladder : {&event, &fixed, &automatic}) {
        for (std::size_t k = 0; k < ladder->size(); ++k) {
            const LadderRow& row = (*ladder)[k];
            EXPECT_TRUE(row.report.completed) << row.setting;
            EXPECT_GT(row.report.samples.back().failures, 0u) << row.setting;
            if (k > 0) {
                EXPECT_LT(row.error, (*ladder)[k - 1].error) << row.setting;
            }
        }
    }
    // The tightest rows must be close to the reference; the bounds leave about a factor 2 of
    // headroom over the errors the ladders print.
    EXPECT_LT(event.back().error, 1e-2);
    EXPECT_LT(automatic.back().error, 6e-2);
}

/// What the learned redistribution buys: at the same trigger eps its curve is closer to the
/// tight reference than either frozen model's, with no more relaxations than frozen
/// deformation needs at a 3x tighter eps.
TEST(Clock, LearnedRedistributionIsMoreAccurateThanFrozenModelsAtEqualEps) {
    ClockScene ref0;
    ref0.settings = test::eventSettings(0.01);
    const ClockReport ref = ref0.run();
    ASSERT_TRUE(ref.completed) << ref.message;
    const auto at = [](LoadModelKind model, double eps) {
        ClockSettings s = test::eventSettings(eps);
        s.event.loadModel = model;
        return s;
    };
    const std::vector<LadderRow> rows = {
        test::ladderRow("redistribution 0.1", at(LoadModelKind::LearnedRedistribution, 0.1), ref),
        test::ladderRow("frozen-deformation 0.1", at(LoadModelKind::FrozenDeformation, 0.1), ref),
        test::ladderRow("frozen-load 0.1", at(LoadModelKind::FrozenLoad, 0.1), ref),
        test::ladderRow("frozen-deform. 0.03", at(LoadModelKind::FrozenDeformation, 0.03), ref)};
    test::printLadder("load models at equal eps (error vs frozen-load eps 0.01)", rows);
    for (const LadderRow& row : rows) {
        EXPECT_TRUE(row.report.completed) << row.setting;
        EXPECT_GT(row.report.samples.back().failures, 0u) << row.setting;
    }
    EXPECT_LT(rows[0].error, rows[1].error);
    EXPECT_LT(rows[0].error, rows[2].error);
    EXPECT_LE(rows[0].report.relaxations, rows[3].report.relaxations);
}

/// Predicted output samples (EventClockSettings::predictOutputs) cost no relaxation and stay
/// close to samples taken after a relaxation at every output time.
TEST(Clock, PredictedOutputsSaveRelaxationsAndMatchRelaxedSamples) {
    ClockScene c;
    c.settings = test::eventSettings(0.1);
    c.settings.event.loadModel = LoadModelKind::LearnedRedistribution;
    c.settings.event.predictOutputs = false;
    const ClockReport relaxed = c.run();
    c.settings.event.predictOutputs = true;
    const ClockReport predicted = c.run();
    ASSERT_TRUE(relaxed.completed) << relaxed.message;
    ASSERT_TRUE(predicted.completed) << predicted.message;
    ASSERT_EQ(predicted.samples.size(), relaxed.samples.size());
    EXPECT_LT(predicted.relaxations, relaxed.relaxations);
    const double error = test::curveError(predicted, relaxed);
    std::printf("predicted outputs: %zu relaxations against %zu, curve difference %.3e\n",
                predicted.relaxations, relaxed.relaxations, error);
    EXPECT_LT(error, 5e-3);  // only output relaxations are replaced: the curves stay close
    for (std::size_t k = 1; k < predicted.samples.size(); ++k)
        EXPECT_GE(predicted.samples[k].convergence,
                  predicted.samples[k - 1].convergence - test::displacementNoise());
}

TEST(Clock, PredictedOutputsStillEndAtAnEquilibrium) {
    ClockScene c;
    c.settings = test::eventSettings(0.1);
    c.settings.event.loadModel = LoadModelKind::LearnedRedistribution;
    c.settings.event.predictOutputs = true;
    engine::Simulation sim = ClockScene::block();
    const ClockReport r = runClock(sim, c.law, c.settings);
    ASSERT_TRUE(r.completed) << r.message;
    EXPECT_DOUBLE_EQ(sim.time(), c.settings.endTime);
    // The end state was relaxed, not predicted: relaxing again converges at the first check.
    const engine::RelaxResult again = sim.relax(c.settings.relax);
    EXPECT_TRUE(again.converged);
    EXPECT_EQ(again.cycles, 0);
}

void expectRejected(const ClockSettings& s, const std::string& key) {
    try {
        s.validate();
        ADD_FAILURE() << "accepted, expected " << key;
    } catch (const engine::ParameterError& e) {
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
}

TEST(Clock, BadSettingsAreRejectedNamingTheKey) {
    ClockSettings good;
    good.endTime = 10.0;
    good.outputTimes = {1.0, 10.0};
    EXPECT_NO_THROW(good.validate());
    ClockSettings s = good;
    s.endTime = 0.0;
    expectRejected(s, "clock.endTime");
    s = good;
    s.outputTimes = {2.0, 1.0};
    expectRejected(s, "clock.outputTimes");
    s.outputTimes = {1.0, 11.0};
    expectRejected(s, "clock.outputTimes");
    s.outputTimes = {0.0};
    expectRejected(s, "clock.outputTimes");
    s = good;
    s.kind = ClockKind::Stepped;
    s.stepped.automatic = false;
    s.stepped.fixedStep = -1.0;
    expectRejected(s, "clock.stepped.fixedStep");
    s = good;
    s.event.integrator.relTol = 0.0;
    expectRejected(s, "clock.event.integrator");
    s = good;
    s.event.learningFraction = 0.0;
    expectRejected(s, "clock.event.learningFraction");
    s = good;
    s.kind = ClockKind::Stepped;
    s.stepped.relaxBlock = -1;
    expectRejected(s, "clock.stepped.relaxBlock");
    // runClock validates too, and needs a servo.
    engine::Simulation sim = ClockScene::block();
    CorrosionLaw law;
    EXPECT_THROW(runClock(sim, law, ClockSettings{}), engine::ParameterError);
    engine::Simulation bare;
    EXPECT_THROW(runClock(bare, law, good), engine::ParameterError);
}

}  // namespace
}  // namespace agedem::corrosion

TEST(ClockHardCases, StiffPfcServoAndSteepLawStayStable) {
    // Hard case from issue 4: a stiff servo (PFC mode at the largest gain factor, 1) and a steep
    // law (beta2 = 60) at once. The run must finish with finite
    // convergence, the platen within tolerance at every accepted equilibrium, and no bond
    // growing back.
    agedem::test::ClockScene scene;
    scene.law.beta2 = 60.0;
    scene.law.beta1 = 1e-10 * std::exp(-40.0 * 0.7);  // same rate as beta2 = 20 at sigma/sc 0.7
    agedem::engine::Simulation sim = agedem::test::clockBlock(
        4, agedem::test::ClockScene::kLoad, agedem::test::ClockScene::kSigmaCMean);
    agedem::engine::ServoSettings servo = sim.servo();
    servo.mode = agedem::engine::ServoMode::Pfc;
    servo.gainFactor = 1.0;
    sim.enableServo(servo);
    const auto r0 = sim.bonds()->radius;
    const agedem::corrosion::ClockReport r =
        agedem::corrosion::runClock(sim, scene.law, scene.settings);
    ASSERT_TRUE(r.completed) << r.message;
    EXPECT_LE(r.worstServoError, agedem::test::ClockScene::kServoTolerance);
    for (const auto& s : r.samples) EXPECT_TRUE(std::isfinite(s.convergence));
    const auto& rb = sim.bonds()->radius;
    for (std::size_t b = 0; b < rb.size(); ++b) EXPECT_LE(rb[b], r0[b]) << "bond " << b;
}

namespace agedem::corrosion {
namespace {

// N on a corner sphere, diagonally outwards, at beta2 = 10: its three bonds then corrode
// through within the run (below about 3.0e-2 N they outlive it) without breaking at load
// application (from about 3.35e-2 N).
constexpr double kPull = 3.15e-2;

// CVODE steps per advance: enough for the clock block's first intervals, not for all of them.
constexpr long kStepBudget = 400;

TEST(Clock, ARunWhoseRelaxationFailsEndsWithItsLastEquilibrium) {
    // A corner sphere of the clock block pulled sideways: its bonds are in tension, corrode and
    // break, and then the pull has nothing to resist it, so the next relaxation finds no
    // equilibrium (a runaway) and the run ends part-way. Its curve must not end at the last
    // output time before that, up to an output interval early, but at its last equilibrium.
    const Case c;
    engine::Simulation sim = Case::block();
    const auto& pos = sim.particles().position();
    std::size_t corner = 0;
    for (std::size_t p = 1; p < pos.size(); ++p)
        if (pos[p].sum() < pos[corner].sum()) corner = p;
    sim.applyLoad(static_cast<engine::ParticleIndex>(corner),
                  -kPull * engine::Vec3(1.0, 1.0, 1.0).normalized());
    CorrosionLaw law = c.law;
    law.beta2 = 10.0;
    const ClockReport r = runClock(sim, law, c.settings);
    ASSERT_FALSE(r.completed) << "the pull must end the run part-way";
    ASSERT_NE(r.message.find("runaway"), std::string::npos) << r.message;
    ASSERT_GE(r.samples.size(), 2u);
    const ConvergenceSample& last = r.samples.back();
    // Not an output time: the equilibrium after the last event before the failing relaxation.
    EXPECT_EQ(std::count(c.settings.outputTimes.begin(), c.settings.outputTimes.end(), last.time),
              0)
        << last.time;
    EXPECT_GT(last.time, r.samples[r.samples.size() - 2].time);
    EXPECT_LT(last.time, sim.time()) << "an equilibrium before the one that failed";
    // It is that equilibrium's state: every failure up to it, none of the failing event's.
    std::size_t upTo = 0, after = 0;
    for (std::size_t k = r.loadApplicationFailures; k < sim.failures().size(); ++k)
        (sim.failures()[k].time <= last.time ? upTo : after) += 1;
    EXPECT_EQ(last.failures, upTo);
    EXPECT_GT(after, 0u) << "the failing relaxation followed a failure";
    EXPECT_TRUE(std::isfinite(last.convergence));
    EXPECT_GE(last.convergence,
              r.samples[r.samples.size() - 2].convergence - test::displacementNoise());
}

TEST(Clock, ARunWhoseIntegrationFailsEndsWithItsLastEquilibriumInsteadOfThrowing) {
    // An integration that cannot go on (here: a step budget per advance too small for the
    // later intervals, which need more CVODE steps than the first ones) ends the run as a
    // failed relaxation does: a report that says why, the curve up to the last equilibrium,
    // and no exception out of the clock (a calibration or sweep keeps such a run as failed).
    Case c;
    const ClockReport full = c.run();
    ASSERT_TRUE(full.completed) << full.message;
    c.settings.event.integrator.maxStepsPerAdvance = kStepBudget;
    engine::Simulation sim = Case::block();
    ClockReport r;
    ASSERT_NO_THROW(r = runClock(sim, c.law, c.settings));
    EXPECT_FALSE(r.completed);
    EXPECT_NE(r.message.find("diameter integration after t = "), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("maxStepsPerAdvance"), std::string::npos) << r.message;
    ASSERT_GE(r.samples.size(), 2u) << "the budget must allow the first intervals";
    ASSERT_LT(r.samples.size(), full.samples.size());
    // Up to its end the curve is the full run's, sample for sample: the same path.
    for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
        EXPECT_EQ(r.samples[k].time, full.samples[k].time);
        EXPECT_EQ(r.samples[k].convergence, full.samples[k].convergence);
    }
    EXPECT_TRUE(std::isfinite(r.samples.back().convergence));
    EXPECT_LE(r.samples.back().time, sim.time());
}

}  // namespace
}  // namespace agedem::corrosion
