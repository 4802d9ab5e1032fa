// DiameterIntegrator behaviour: activation, triggers, stop times, restarts and the hard cases of
// issue 4 (beta2 = 100, stress at strength, never-active bonds, simultaneous failures,
// implosion, 14 decades of failure times in one run).
#include "SingleBondFixtures.hpp"

#include <agedem/corrosion/DiameterIntegrator.hpp>
#include <agedem/corrosion/Oracles.hpp>

#include <cvode/cvode.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace agedem::corrosion {
namespace {

using namespace testing;

constexpr double kInf = std::numeric_limits<double>::infinity();

DiameterIntegratorSettings tight() {
    DiameterIntegratorSettings s;
    s.relTol = 1e-11;
    s.absTolFraction = 1e-15;
    return s;
}

/// Constant-stress bonds (FrozenDeformation, axial only) at the given sigma/sigma_c.
FrozenDeformation constantStress(const std::vector<double>& ratios) {
    FrozenDeformation m;
    m.resize(ratios.size());
    for (std::size_t i = 0; i < ratios.size(); ++i)
        m.assign(i, {ratios[i] * kSigmaC / kKn, 0.0, 0.0, 0.0}, kKn, kKn);
    return m;
}

/// Checks the invariants every run must keep: finite, positive, never increasing.
void expectSane(std::span<const double> d, std::vector<double>& previous) {
    ASSERT_EQ(d.size(), previous.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
        EXPECT_TRUE(std::isfinite(d[i]));
        EXPECT_GT(d[i], 0.0);
        EXPECT_LE(d[i], previous[i]) << "diameter increased, bond " << i;
        previous[i] = d[i];
    }
}

TEST(Activation, NoDecayBelowActivationStress) {
    const CorrosionLaw law = makeLaw(20.0, 0.5 * kSigmaC);
    const CorrodingBonds bonds = makeBonds(2);
    const FrozenDeformation model = constantStress({0.4999, 0.3});
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    EXPECT_EQ(integ.corrodingCount(), 0u);
    AdvanceResult r = integ.advance(1e9);
    EXPECT_EQ(r.status, AdvanceStatus::StopTime);
    EXPECT_EQ(r.time, 1e9);
    EXPECT_EQ(integ.diameters()[0], kD0);
    EXPECT_EQ(integ.diameters()[1], kD0);
    r = integ.advance(kInf);
    EXPECT_EQ(r.status, AdvanceStatus::Quiescent);
    EXPECT_TRUE(std::isinf(r.time));
    EXPECT_EQ(integ.stats().sessions, 0);  // CVODE never started
}

TEST(Activation, BendingUnderFrozenDeformationDeactivates) {
    // sigma(D) = kn (un + theta D/2) falls as D shrinks; corrosion stops where sigma = sigma_a.
    const double sigmaA = 0.3 * kSigmaC;
    const CorrosionLaw law = makeLaw(20.0, sigmaA);
    const CorrodingBonds bonds = makeBonds(1);
    FrozenDeformation model;
    model.resize(1);
    const double un = 0.1 * kSigmaC / kKn;
    const double theta = 2.0 * 0.4 * kSigmaC / (kKn * kD0);  // bending part 0.4 sigma_c at D0
    model.assign(0, {un, 0.0, 0.0, theta}, kKn, kKn);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    ASSERT_EQ(integ.corrodingCount(), 1u);
    const AdvanceResult r = integ.advance(kInf);
    EXPECT_EQ(r.status, AdvanceStatus::Quiescent);
    const double dStop = 2.0 * (sigmaA / kKn - un) / theta;  // = 0.5 D0
    EXPECT_NEAR(integ.diameters()[0], dStop, 1e-8 * dStop);
    EXPECT_FALSE(integ.isCorroding(0));
}

TEST(Trigger, StopsWhenAreaFractionDroppedByEps) {
    const CorrosionLaw law = makeLaw(20.0);
    const CorrodingBonds bonds = makeBonds(1);
    const FrozenDeformation model = constantStress({0.5});
    DiameterIntegratorSettings s = tight();
    s.reequilibrationFraction = 0.1;
    DiameterIntegrator integ(law, bonds, model, s);
    integ.reinit(0.0, bonds.diameter0);
    const double rate = law.rate(0.5 * kSigmaC, kSigmaC);
    AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Reequilibrate);
    ASSERT_EQ(r.triggered.size(), 1u);
    // (D/D0)^2 = 0.9 at constant rate: D = sqrt(0.9) D0 at t = (1 - sqrt 0.9) D0 / rate.
    EXPECT_NEAR(r.time, (1.0 - std::sqrt(0.9)) * kD0 / rate, 1e-9 * r.time);
    EXPECT_NEAR(integ.diameters()[0], std::sqrt(0.9) * kD0, 1e-9 * kD0);
    // Continuing without reinit re-arms eps below the trigger point.
    r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Reequilibrate);
    EXPECT_NEAR(integ.diameters()[0], std::sqrt(0.8) * kD0, 1e-9 * kD0);
    // After the "relaxation" the clock reinitialises: reference reset to the current D.
    std::vector<double> d(integ.diameters().begin(), integ.diameters().end());
    integ.reinit(r.time, d);
    r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Reequilibrate);
    EXPECT_NEAR(integ.diameters()[0], std::sqrt(0.7) * kD0, 1e-9 * kD0);
}

TEST(StopTime, OutputTimesDoNotChangeTheFailureTime) {
    const CorrosionLaw law = makeLaw(20.0);
    const CorrodingBonds bonds = makeBonds(1);
    const double force = axialForceFor(0.6 * kSigmaC, kD0);
    FrozenLoad model = singleBondLoad(force);
    const double tf = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    std::vector<double> prev(bonds.diameter0);
    AdvanceResult r;
    int outputs = 0;
    for (double tOut = tf / 7.0;; tOut += tf / 7.0) {
        r = integ.advance(tOut);
        expectSane(integ.diameters(), prev);
        if (r.status != AdvanceStatus::StopTime) break;
        EXPECT_EQ(r.time, tOut);
        EXPECT_EQ(integ.time(), tOut);
        ++outputs;
    }
    EXPECT_EQ(outputs, 6);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    EXPECT_NEAR(r.time, tf, 1e-6 * tf);
}

TEST(Restart, CompactionRecreatesTheSession) {
    const CorrosionLaw law = makeLaw(20.0);
    CorrodingBonds bonds = makeBonds(3);
    FrozenDeformation model = constantStress({0.5, 0.6, 0.7});
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    EXPECT_EQ(r.failures[0].bond, 2u);
    // The clock compacts the failed slot away: 2 slots now.
    bonds = makeBonds(2);
    model = constantStress({0.5, 0.6});
    std::vector<double> d(integ.diameters().begin(), integ.diameters().begin() + 2);
    integ.reinit(r.time, d);
    r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    EXPECT_EQ(r.failures[0].bond, 1u);
    const double expected = oracle::constantStressTimeToFailure(law, kD0, 0.6 * kSigmaC, kSigmaC);
    EXPECT_NEAR(r.time, expected, 1e-6 * expected);
    EXPECT_EQ(integ.stats().sessions, 2);
}

TEST(HardCases, Beta2HundredNearStrength) {
    const CorrosionLaw law = makeLaw(100.0);
    for (double ratio : {0.5, 0.99, 0.999}) {
        const CorrodingBonds bonds = makeBonds(1);
        const double force = axialForceFor(ratio * kSigmaC, kD0);
        FrozenLoad model = singleBondLoad(force);
        DiameterIntegrator integ(law, bonds, model, tight());
        integ.reinit(0.0, bonds.diameter0);
        const AdvanceResult r = integ.advance(kInf);
        ASSERT_EQ(r.status, AdvanceStatus::Failure);
        const double tf = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
        EXPECT_NEAR(r.time, tf, 1e-6 * tf) << ratio;
        EXPECT_TRUE(std::isfinite(integ.diameters()[0]));
    }
}

TEST(HardCases, StressWithinOneNanoOfStrength) {
    const CorrosionLaw law = makeLaw(40.0);
    const CorrodingBonds bonds = makeBonds(1);
    const double force = axialForceFor((1.0 - 1e-9) * kSigmaC, kD0);
    FrozenLoad model = singleBondLoad(force);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    const AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    const double tf = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
    EXPECT_GT(r.time, 0.0);
    // The bond only loses 5e-10 D0 before failing: relTol x D (2e-16 m) is 2 % of that and D
    // itself carries 3e6 ULPs of it, so 1e-6 is out of reach when integrating D and the bound
    // allows for that rounding. Integrating the loss D_eq - D instead would remove it.
    EXPECT_NEAR(r.time, tf, 1e-4 * tf);
    // At the strength exactly: failure at t0, no CVODE call.
    model.assign(0, axialForceFor(kSigmaC, kD0) * (1 + 1e-15), 0, 0, 0);
    DiameterIntegrator at(law, bonds, model, tight());
    at.reinit(5.0, bonds.diameter0);
    const AdvanceResult r0 = at.advance(kInf);
    ASSERT_EQ(r0.status, AdvanceStatus::Failure);
    EXPECT_EQ(r0.time, 5.0);
    EXPECT_EQ(at.stats().sessions, 0);
}

TEST(HardCases, NeverActivatesIsInfinite) {
    // Compressed bond: sigma < 0 < sigma_a at every D down to implosion (FrozenLoad Fn < 0 and
    // no moment: sigma = 4 Fn/(pi D^2) only gets more negative).
    const CorrosionLaw law = makeLaw(20.0, 1e6);
    const CorrodingBonds bonds = makeBonds(1);
    FrozenLoad model;
    model.resize(1);
    model.assign(0, -0.1, 0, 0, 0);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    const AdvanceResult r = integ.advance(kInf);
    EXPECT_EQ(r.status, AdvanceStatus::Quiescent);
    EXPECT_EQ(r.time, kInf);
    EXPECT_TRUE(r.failures.empty());
}

TEST(HardCases, IdenticalBondsFailTogether) {
    const std::size_t n = 200;
    const CorrosionLaw law = makeLaw(30.0);
    const CorrodingBonds bonds = makeBonds(n);
    FrozenLoad model;
    model.resize(n);
    const double force = axialForceFor(0.7 * kSigmaC, kD0);
    for (std::size_t i = 0; i < n; ++i) model.assign(i, force, 0, 0, 0);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    const AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    EXPECT_EQ(r.failures.size(), n);
    const double tf = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
    EXPECT_NEAR(r.time, tf, 1e-6 * tf);
    for (const CorrosionFailure& f : r.failures) EXPECT_EQ(f.time, r.time);
    EXPECT_EQ(integ.advance(kInf).status, AdvanceStatus::Quiescent);
}

TEST(HardCases, ImplosionAsDiameterVanishes) {
    // Constant stress: D -> lambda_imp D0 linearly; with a tiny implosion fraction D -> ~0.
    CorrosionLaw law = makeLaw(10.0);
    law.implosionFraction = 1e-6;
    const CorrodingBonds bonds = makeBonds(1);
    const FrozenDeformation model = constantStress({0.5});
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    const AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Implosion);
    EXPECT_EQ(r.failures[0].cause(), engine::FailureCause::Implosion);
    const double tf = oracle::constantStressTimeToFailure(law, kD0, 0.5 * kSigmaC, kSigmaC);
    EXPECT_NEAR(r.time, tf, 1e-6 * tf);
    EXPECT_GT(integ.diameters()[0], 0.0);
    EXPECT_NEAR(integ.diameters()[0], 1e-6 * kD0, 1e-3 * 1e-6 * kD0);
}

TEST(HardCases, FourteenDecadesInOneRun) {
    // Bonds whose constant-stress implosion times are 1e-6, 1e-5, ..., 1e8 s, in one run.
    CorrosionLaw law = makeLaw(40.0);
    law.beta1 = 1e-13;
    const double base = kD0 * (1.0 - law.implosionFraction) / law.beta1;  // t_f at sigma = 0
    std::vector<double> ratios, times;
    for (int e = 8; e >= -6; --e) {
        times.push_back(std::pow(10.0, e));
        ratios.push_back(std::log(base / times.back()) / law.beta2);
    }
    const CorrodingBonds bonds = makeBonds(ratios.size());
    const FrozenDeformation model = constantStress(ratios);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(0.0, bonds.diameter0);
    std::vector<double> prev(bonds.diameter0);
    std::size_t failed = 0;
    double last = 0.0;
    for (;;) {
        const AdvanceResult r = integ.advance(kInf);
        expectSane(integ.diameters(), prev);
        if (r.status == AdvanceStatus::Quiescent) break;
        ASSERT_EQ(r.status, AdvanceStatus::Failure);
        ASSERT_EQ(r.failures.size(), 1u);
        const std::size_t b = r.failures[0].bond;
        EXPECT_NEAR(r.time, times[b], 1e-6 * times[b]) << "bond " << b;
        EXPECT_GE(r.time, last);
        last = r.time;
        ++failed;
    }
    EXPECT_EQ(failed, ratios.size());
}

TEST(HardCases, ALimitWithinTheRoundOffOfALateTimeIsReachedNotRefused) {
    // Late in a run (t = 1e6 s, where one ulp of t is ~1e-10 s) a bond whose constant-stress
    // lifetime is ~1e-13 s: CVODE refuses a first output time within twice the round-off of t,
    // so the first step must reach past it. The fast bond fails at once; the slow one at its
    // own time after it.
    CorrosionLaw law = makeLaw(60.0);
    const double t0 = 1e6;
    const double base = kD0 * (1.0 - law.implosionFraction) / law.beta1;  // t_f at sigma = 0
    const double fastLife = 1e-13, slowLife = 1e3;
    const std::vector<double> ratios = {std::log(base / fastLife) / law.beta2,
                                        std::log(base / slowLife) / law.beta2};
    ASSERT_LT(ratios[0], 1.0);  // below the strength: the implosion is the limit
    const CorrodingBonds bonds = makeBonds(2);
    const FrozenDeformation model = constantStress(ratios);
    DiameterIntegrator integ(law, bonds, model, tight());
    integ.reinit(t0, bonds.diameter0);
    AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].bond, 0u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Implosion);
    EXPECT_GE(r.time, t0);
    EXPECT_LE(r.time - t0, 1e-9);  // a few ulps of t: the lifetime itself is unresolvable
    r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    EXPECT_EQ(r.failures[0].bond, 1u);
    EXPECT_NEAR(r.time - t0, slowLife, 1e-6 * slowLife);
    EXPECT_EQ(integ.advance(kInf).status, AdvanceStatus::Quiescent);
}

TEST(HardCases, AStopTimeWithinTheRoundOffOfTIsReachedWithoutAStep) {
    const CorrosionLaw law = makeLaw(20.0);
    const CorrodingBonds bonds = makeBonds(1);
    const FrozenDeformation model = constantStress({0.5});
    DiameterIntegrator integ(law, bonds, model, tight());
    const double t0 = 1e6;
    integ.reinit(t0, bonds.diameter0);
    const double next = std::nextafter(t0, kInf);
    const AdvanceResult r = integ.advance(next);
    EXPECT_EQ(r.status, AdvanceStatus::StopTime);
    EXPECT_EQ(r.time, next);
    EXPECT_EQ(integ.diameters()[0], kD0);
    // and the bond still fails at its own time afterwards
    const double tf = oracle::constantStressTimeToFailure(law, kD0, 0.5 * kSigmaC, kSigmaC);
    const AdvanceResult f = integ.advance(kInf);
    ASSERT_EQ(f.status, AdvanceStatus::Failure);
    EXPECT_NEAR(f.time - t0, tf, 1e-6 * tf);
}

TEST(CvodeSession, CheckThrowsWithFunctionAndFlagName) {
    try {
        check(CV_MEM_NULL, "CVodeFoo");
        FAIL();
    } catch (const SolverError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("CVodeFoo"), std::string::npos) << what;
        EXPECT_NE(what.find("CV_MEM_NULL"), std::string::npos) << what;
        EXPECT_EQ(e.flag(), CV_MEM_NULL);
    }
    EXPECT_NO_THROW(check(CV_SUCCESS, "CVode"));
}

struct Decay final : CvodeProblem {
    bool throwNow = false;
    void rhs(double, std::span<const double> y, std::span<double> ydot) override {
        if (throwNow) throw std::runtime_error("rhs boom");
        for (std::size_t i = 0; i < y.size(); ++i) ydot[i] = -y[i];
    }
    void roots(double, std::span<const double> y, std::span<double> g) override {
        g[0] = y[0] - 0.5;
    }
};

TEST(CvodeSession, MovableRootFindingAndCallbackExceptions) {
    Decay problem;
    std::vector<double> y0{1.0};
    CvodeSession a(1, 1, problem, 0.0, y0);
    std::vector<double> atol{1e-12};
    a.setTolerances(1e-10, atol);
    CvodeSession b(std::move(a));  // moved: user data stays valid (pimpl)
    double t = 0.0;
    CvodeSession::Status s = CvodeSession::Status::Step;
    while (s != CvodeSession::Status::Root) s = b.step(10.0, t);
    EXPECT_NEAR(t, std::log(2.0), 1e-8);
    problem.throwNow = true;
    EXPECT_THROW(
        {
            for (int k = 0; k < 10; ++k) b.step(10.0, t);
        },
        std::runtime_error);
}

}  // namespace
}  // namespace agedem::corrosion
