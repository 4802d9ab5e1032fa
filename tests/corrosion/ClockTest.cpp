// The stepped (physics.md 5.2) and event (physics.md 5.3) clocks on a small bonded block under a
// servo platen.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace agedem::corrosion {
namespace {

double envOr(const char* k, double d) {
    const char* v = std::getenv(k);
    return v ? std::atof(v) : d;
}

TEST(Clock, DISABLED_Calibrate) {
    auto sim = test::clockBlock(int(envOr("N", 4)), envOr("F", 0.05), 1e12);
    engine::RelaxSettings rs;
    rs.ratio = envOr("RATIO", 1e-4);
    rs.maxCycles = 200000;
    auto r = sim.relax(rs);
    std::printf("converged %d cycles %ld servo %g\n", r.converged, r.cycles, sim.servoError());
    std::vector<double> s;
    std::printf("bonds %zu\n", sim.bonds()->size());
    for (std::size_t b = 0; b < sim.bonds()->size(); ++b)
        s.push_back(sim.bondStress(static_cast<engine::BondIndex>(b)).sigma);
    std::sort(s.begin(), s.end());
    for (std::size_t k = 0; k < s.size(); k += s.size() / 20) std::printf("%zu %g\n", k, s[k]);
    std::printf("max %g n %zu\n", s.back(), s.size());
}

TEST(Clock, DISABLED_Explore) {
    auto sim = test::clockBlock(int(envOr("N", 4)), envOr("F", 0.05), envOr("SC", 8e8));
    CorrosionLaw law;
    law.beta1 = envOr("B1", 1.5e-11);
    law.beta2 = envOr("B2", 10);
    law.activationStress = envOr("SA", 1e8);
    ClockSettings cs;
    cs.kind = envOr("KIND", 1) > 0.5 ? ClockKind::Event : ClockKind::Stepped;
    cs.endTime = envOr("T", 1000);
    for (int k = 1; k <= 10; ++k) cs.outputTimes.push_back(0.1 * k * cs.endTime);
    cs.relax.ratio = envOr("RATIO", 1e-5);
    cs.relax.maxCycles = 200000;
    cs.event.integrator.reequilibrationFraction = envOr("EPS", 0.03);
    cs.event.loadModel =
        envOr("FL", 0) > 0.5 ? LoadModelKind::FrozenLoad : LoadModelKind::FrozenDeformation;
    cs.stepped.automatic = envOr("DT", 0) <= 0;
    cs.stepped.fixedStep = envOr("DT", 0);
    const ClockReport r = runClock(sim, law, cs);
    for (const auto& s : r.samples)
        std::printf("t %g conv %.6e F %g fail %zu active %zu\n", s.time, s.convergence,
                    s.platenForce, s.failures, s.activeBonds);
    std::printf(
        "completed %d msg %s relax %zu cycles %ld steps %ld loadfail %zu fail %zu servo %g wall "
        "%.2f sessions %ld cvsteps %ld\n",
        r.completed, r.message.c_str(), r.relaxations, r.relaxCycles, r.steps,
        r.loadApplicationFailures, r.failures, r.worstServoError, r.wallSeconds,
        r.integrator.sessions, r.integrator.steps);
}

/// The calibrated case: 3x3x3 block, 0.5 N on the lid, sigma_c ~ U(0.8, 1.2) x 30 MPa (peak
/// tensile rim stresses at t = 0 reach ~50 MPa, so ~18 bonds break at load application),
/// beta2 = 15, beta1 = 1e-12 m/s, sigma_a = 5 MPa, 1000 s.
struct Case {
    CorrosionLaw law;
    ClockSettings settings;
    Case() {
        law.beta1 = 1e-12;
        law.beta2 = 15.0;
        law.activationStress = 5e6;
        settings.endTime = 1000.0;
        for (int k = 1; k <= 10; ++k) settings.outputTimes.push_back(100.0 * k);
        settings.relax.ratio = 1e-4;
        settings.relax.maxCycles = 200000;
        settings.event.loadModel = LoadModelKind::FrozenLoad;
        settings.event.integrator.reequilibrationFraction = 0.1;
    }
    ClockReport run() const {
        engine::Simulation sim = test::clockBlock(3, 0.5, 3e7);
        return runClock(sim, law, settings);
    }
};

constexpr double kServoTolerance = 1e-4;  // clockBlock's servo tolerance

/// Platen displacement noise allowed between two samples (m): twice the servo tolerance times
/// the load over the block's secant stiffness, measured here (0.5 N -> 0.505 N).
double displacementNoise() {
    engine::Simulation sim = test::clockBlock(3, 0.5, 3e7);
    engine::RelaxSettings rs;
    rs.ratio = 1e-4;
    rs.maxCycles = 200000;
    sim.relax(rs);
    const double z0 = sim.wall(1).point.z();
    sim.setServoTarget(0.505);
    sim.relax(rs);
    const double stiffness = 0.005 / std::abs(z0 - sim.wall(1).point.z());
    return 2.0 * kServoTolerance * 0.5 / stiffness;
}

void expectSane(const ClockReport& r, const ClockSettings& s) {
    static const double noise = displacementNoise();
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
    EXPECT_GT(r.samples.back().failures, 0u);  // corrosion failures after load application
    EXPECT_GT(r.loadApplicationFailures, 0u);
    EXPECT_EQ(r.failures, r.loadApplicationFailures + r.samples.back().failures);
    EXPECT_EQ(r.integrator.sessions, 1);
    std::printf(
        "event eps 0.1: %zu relaxations, %ld cycles, %zu failures, conv(T) = %.6e m, "
        "%.2f s\n",
        r.relaxations, r.relaxCycles, r.failures, r.samples.back().convergence, r.wallSeconds);
}

TEST(Clock, SteppedClockFixedStepRuns) {
    Case c;
    c.settings.kind = ClockKind::Stepped;
    c.settings.stepped.automatic = false;
    c.settings.stepped.fixedStep = 100.0;
    const ClockReport r = c.run();
    expectSane(r, c.settings);
    EXPECT_EQ(r.steps, 10);  // 1000 s / 100 s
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
    // runClock validates too, and needs a servo.
    engine::Simulation sim = test::clockBlock(3, 0.5, 3e7);
    CorrosionLaw law;
    EXPECT_THROW(runClock(sim, law, ClockSettings{}), engine::ParameterError);
    engine::Simulation bare;
    EXPECT_THROW(runClock(bare, law, good), engine::ParameterError);
}

}  // namespace
}  // namespace agedem::corrosion
