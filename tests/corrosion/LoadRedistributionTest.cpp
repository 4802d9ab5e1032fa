// The learned load-redistribution model (LoadRedistribution.hpp): the shed load Lambda, the
// secant learner against a synthetic linear response, and the integrator's watched bonds
// (activation and overload of bonds below sigma_a) against closed-form times.
#include "SingleBondFixtures.hpp"

#include <agedem/corrosion/DiameterIntegrator.hpp>
#include <agedem/corrosion/LoadRedistribution.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace agedem::corrosion {
namespace {

using namespace testing;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// n bonds with axial-only frozen deformation at sigma_i (Pa) and no shear.
LearnedRedistribution axialModel(const std::vector<double>& sigma, double d) {
    LearnedRedistribution m;
    m.resize(sigma.size());
    for (std::size_t i = 0; i < sigma.size(); ++i) {
        m.frozen.assign(i, {sigma[i] / kKn, 0.0, 0.0, 0.0}, kKn, kKn);
        m.diameter[i] = d;
    }
    return m;
}

double area(double d) {
    return 0.25 * std::numbers::pi * d * d;
}

const std::vector<std::uint8_t> kOne2 = {1, 1};  // two intact bonds

/// CVODE tolerances tight enough for the closed-form times below (1e-6 relative).
DiameterIntegratorSettings tightTolerances() {
    DiameterIntegratorSettings s;
    s.relTol = 1e-11;
    s.absTolFraction = 1e-15;
    return s;
}

TEST(LearnedRedistribution, ShedLoadIsTheForceLostUnderFrozenDeformation) {
    LearnedRedistribution m = axialModel({4e8, 6e8, 1e8}, kD0);
    m.shedWeight = {4e8 * area(kD0), 6e8 * area(kD0), 0.0};  // bond 2 does not corrode
    m.indexContributors();
    const double d0 = 0.8 * kD0, d1 = 0.0;  // bond 1 failed: all of its load is shed
    const double expected = 4e8 * area(kD0) * (1.0 - 0.64) + 6e8 * area(kD0);
    EXPECT_NEAR(m.shedLoad(std::vector<double>{d0, d1, 0.5 * kD0}), expected, 1e-12 * expected);
    EXPECT_EQ(m.shedLoad(std::vector<double>{kD0, kD0, kD0}), 0.0);
    EXPECT_TRUE(m.coupled());
}

TEST(LearnedRedistribution, StressIsFrozenDeformationPlusSensitivityTimesShedLoad) {
    LearnedRedistribution m = axialModel({4e8, 1e8}, kD0);
    m.shedWeight = {4e8 * area(kD0), 0.0};
    m.rhoSigma = {0.0, 2e6};  // Pa/N
    m.rhoTau = {0.0, -1e6};
    m.indexContributors();
    const std::vector<double> d = {0.5 * kD0, kD0};
    m.prepare(d);
    const double lambda = 4e8 * area(kD0) * 0.75;
    EXPECT_NEAR(m.stress(1, kD0).sigma, 1e8 + 2e6 * lambda, 1e-9 * 1e8);
    EXPECT_EQ(m.stress(1, kD0).tau, 0.0);                        // |tau| cannot go negative
    EXPECT_NEAR(m.stress(0, 0.5 * kD0).sigma, 4e8, 1e-9 * 4e8);  // own axial stress: frozen
}

/// A synthetic assembly whose response is exactly linear in Lambda: the learner must return the
/// sensitivities it was built with, and the platen sensitivity.
TEST(RedistributionLearner, RecoversALinearResponseExactly) {
    const std::vector<double> sigma = {4e8, 3e8, 1e8};
    LearnedRedistribution model = axialModel(sigma, kD0);
    std::vector<double> weights = {sigma[0] * area(kD0), sigma[1] * area(kD0), 0.0};
    RedistributionLearner learner;
    learner.trendGain = 0.0;
    learner.startWindow(model.frozen, model.diameter, weights, 1e-9);
    const std::vector<double> rhoTrue = {5e5, -2e5, 3e6};  // Pa/N
    const double rhoPlaten = 4e-9;                         // m/N
    const std::vector<double> d = {0.9 * kD0, 0.7 * kD0, kD0};
    const double lambda =
        weights[0] * (1.0 - 0.81) + weights[1] * (1.0 - 0.49);  // bond 2 sheds nothing
    std::vector<engine::pbond::Stress> actual(3);
    for (std::size_t i = 0; i < 3; ++i)
        actual[i] = {sigma[i] + rhoTrue[i] * lambda, 0.0};  // axial stress: D-independent
    const std::vector<std::uint8_t> intact = {1, 1, 1};
    ASSERT_TRUE(learner.learn(actual, d, intact, 1e-9 + rhoPlaten * lambda, false, model));
    for (std::size_t i = 0; i < 3; ++i)
        EXPECT_NEAR(model.rhoSigma[i], rhoTrue[i], 1e-9 * std::abs(rhoTrue[i])) << i;
    EXPECT_NEAR(model.rhoPlaten, rhoPlaten, 1e-9 * rhoPlaten);
    EXPECT_NEAR(learner.lastWindowShed(), lambda, 1e-12 * lambda);
}

TEST(RedistributionLearner, GrowingSecantIsExtrapolatedAndCapped) {
    LearnedRedistribution model = axialModel({4e8, 1e8}, kD0);
    const std::vector<double> weights = {4e8 * area(kD0), 0.0};
    const std::vector<std::uint8_t> intact = {1, 1};
    RedistributionLearner learner;  // trendGain 0.5, maxTrend 2
    const auto window = [&](double rho, double dEnd) {
        learner.startWindow(model.frozen, model.diameter, weights, 0.0);
        const double lambda = weights[0] * (1.0 - (dEnd / kD0) * (dEnd / kD0));
        const std::vector<engine::pbond::Stress> actual = {{4e8, 0.0}, {1e8 + rho * lambda, 0.0}};
        EXPECT_TRUE(
            learner.learn(actual, std::vector<double>{dEnd, kD0}, intact, 0.0, false, model));
    };
    window(1e6, 0.9 * kD0);
    EXPECT_NEAR(model.rhoSigma[1], 1e6, 1e-3);  // no history: the secant itself
    window(1.5e6, 0.9 * kD0);                   // grew by 1.5x: 1.5e6 (1 + 0.5 x 0.5)
    EXPECT_NEAR(model.rhoSigma[1], 1.5e6 * 1.25, 1e-3);
    window(6e6, 0.9 * kD0);  // grew by 4x: capped at 2x
    EXPECT_NEAR(model.rhoSigma[1], 12e6, 1e-3);
    window(3e6, 0.9 * kD0);  // shrank: not extrapolated
    EXPECT_NEAR(model.rhoSigma[1], 3e6, 1e-3);
}

TEST(RedistributionLearner, BrokenWindowFallsBackToFrozenDeformation) {
    LearnedRedistribution model = axialModel({4e8, 1e8}, kD0);
    model.rhoSigma = {1.0, 2.0};
    model.rhoPlaten = 3.0;
    RedistributionLearner learner;
    learner.startWindow(model.frozen, model.diameter, std::vector<double>{4e8 * area(kD0), 0.0},
                        0.0);
    const std::vector<engine::pbond::Stress> actual = {{4e8, 0.0}, {2e8, 0.0}};
    EXPECT_TRUE(
        learner.learn(actual, std::vector<double>{0.9 * kD0, kD0}, kOne2, 1.0, true, model));
    EXPECT_EQ(model.rhoSigma[0], 0.0);
    EXPECT_EQ(model.rhoSigma[1], 0.0);
    EXPECT_EQ(model.rhoPlaten, 0.0);
}

TEST(RedistributionLearner, TooShortWindowIsNotLearnedFrom) {
    LearnedRedistribution model = axialModel({4e8, 1e8}, kD0);
    const std::vector<double> weights = {4e8 * area(kD0), 0.0};
    RedistributionLearner learner;
    learner.startWindow(model.frozen, model.diameter, weights, 0.0);
    const double lambda = weights[0] * (1.0 - 0.81);
    ASSERT_TRUE(
        learner.learn(std::vector<engine::pbond::Stress>{{4e8, 0.0}, {1e8 + 1e6 * lambda, 0.0}},
                      std::vector<double>{0.9 * kD0, kD0}, kOne2, 0.0, false, model));
    // A window shedding 1/10 of the last one (< minWindowFraction = 1/4): rho untouched.
    learner.startWindow(model.frozen, model.diameter, weights, 0.0);
    const double dSmall = kD0 * std::sqrt(1.0 - 0.019);
    EXPECT_FALSE(learner.learn(std::vector<engine::pbond::Stress>{{4e8, 0.0}, {1e8 + 9e9, 0.0}},
                               std::vector<double>{dSmall, kD0}, kOne2, 0.0, false, model));
    EXPECT_NEAR(model.rhoSigma[1], 1e6, 1e-3);
}

/// Bond 0 corrodes at constant axial stress (its diameter falls linearly at rate r); bond 1 sits
/// below sigma_a and gains rho x Lambda(t). Closed form of the instant it reaches sigma_a:
/// Lambda* = (sigma_a - sigma_1)/rho = w0 (1 - (D/D0)^2) -> t* = D0 (1 - sqrt(1 - Lambda*/w0))/r.
TEST(WatchedBonds, BondBelowActivationStartsCorrodingWhenTheShedLoadLiftsIt) {
    const double sigmaA = 0.5 * kSigmaC;
    const CorrosionLaw law = makeLaw(20.0, sigmaA);
    CorrodingBonds bonds = makeBonds(2);
    bonds.watch = {0, 1};
    const double s0 = 0.6 * kSigmaC, s1 = 0.45 * kSigmaC;
    LearnedRedistribution model = axialModel({s0, s1}, kD0);
    const double w0 = s0 * area(kD0);
    model.shedWeight = {w0, 0.0};
    const double lambdaStar = 0.5 * w0;
    model.rhoSigma = {0.0, (sigmaA - s1) / lambdaStar};
    model.indexContributors();
    DiameterIntegrator integ(law, bonds, model, tightTolerances());
    integ.reinit(0.0, bonds.diameter0);
    const IntegratorStats before = integ.stats();
    ASSERT_EQ(integ.corrodingCount(), 1u);
    ASSERT_FALSE(integ.isCorroding(1));
    const double rate = law.rate(s0, kSigmaC);
    const double tStar = kD0 * (1.0 - std::sqrt(1.0 - lambdaStar / w0)) / rate;
    AdvanceResult r = integ.advance(0.999 * tStar);
    EXPECT_EQ(r.status, AdvanceStatus::StopTime);
    EXPECT_FALSE(integ.isCorroding(1));
    EXPECT_EQ(integ.diameters()[1], kD0);
    r = integ.advance(1.001 * tStar);
    EXPECT_EQ(r.status, AdvanceStatus::StopTime);
    ASSERT_TRUE(integ.isCorroding(1));
    // Corroding since t*, at (just above) the activation rate.
    const double lost = kD0 - integ.diameters()[1];
    const double expectedLost = law.rate(sigmaA, kSigmaC) * 0.001 * tStar;
    EXPECT_GT(lost, 0.0);
    EXPECT_NEAR(lost, expectedLost, 0.05 * expectedLost);
    EXPECT_NEAR(integ.diameters()[0], kD0 - rate * 1.001 * tStar, 1e-8 * kD0);
    // The switch changed no rate CVODE sees (the watched entry already moved at the law's rate
    // at sigma_a; docs/physics.md, "Event clock"), so it restarted nothing.
    EXPECT_EQ(integ.stats().reinits, before.reinits);
    EXPECT_EQ(integ.stats().sessions, before.sessions);
}

/// Bond 0 corrodes at a constant axial 0.6 sigma_c and sheds w0 (1 - (D_0/D0)^2); bond 1 sits
/// below sigma_a = 0.5 sigma_c with an axial 0.1 sigma_c and a bending part 0.3 sigma_c (D_1/D0),
/// so that its own thinning lowers its stress: sigma_1 = kn (un + theta D_1 / 2) + rho Lambda.
struct LiftedBendingBond {
    double sigmaA = 0.5 * kSigmaC;
    CorrosionLaw law = makeLaw(20.0, sigmaA);
    CorrodingBonds bonds = makeBonds(2);
    double un = 0.1 * kSigmaC / kKn;
    double theta = 2.0 * 0.3 * kSigmaC / (kKn * kD0);
    double w0 = 0.6 * kSigmaC * area(kD0);
    double rho;
    LearnedRedistribution model = axialModel({0.6 * kSigmaC, 0.0}, kD0);

    explicit LiftedBendingBond(double rhoSigma) : rho(rhoSigma) {
        bonds.watch = {0, 1};
        model.frozen.assign(1, {un, 0.0, 0.0, theta}, kKn, kKn);
        model.shedWeight = {w0, 0.0};
        model.rhoSigma = {0.0, rho};
        model.indexContributors();
    }
    /// The shed load once bond 0 has imploded (its diameter stays at failure).
    double lambdaAtImplosion() const {
        return w0 * (1.0 - law.implosionFraction * law.implosionFraction);
    }
    double sigma1(double d1, double lambda) const {
        return kKn * (un + 0.5 * theta * d1) + rho * lambda;
    }
};

/// Bond 1 is lifted past sigma_a by bond 0's shed load and corrodes; once bond 0 has imploded the
/// shed load stays at its value at failure, and bond 1's own thinning lowers its stress until it
/// is back at sigma_a, where it must stop: closed form sigma_1(D*, Lambda_f) = sigma_a.
TEST(WatchedBonds, ActivatedBondWhoseStressFallsBackStopsAtSigmaA) {
    // sigma_1 reaches sigma_a at Lambda = w0 / 2.
    const LiftedBendingBond c(0.1 * kSigmaC / (0.5 * 0.6 * kSigmaC * area(kD0)));
    DiameterIntegrator integ(c.law, c.bonds, c.model, tightTolerances());
    integ.reinit(0.0, c.bonds.diameter0);
    ASSERT_FALSE(integ.isCorroding(1));
    AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    ASSERT_EQ(r.failures[0].bond, 0u);
    ASSERT_TRUE(integ.isCorroding(1));
    ASSERT_LT(integ.diameters()[1], kD0);  // it did corrode
    // Stopped at sigma_a with nothing left corroding: only an equilibrium can tell whether it
    // stays stopped, so the integrator asks for one.
    r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Reequilibrate) << "bond 1 was not stopped at sigma_a";
    EXPECT_FALSE(integ.isCorroding(1));
    const double dStop = 2.0 * ((c.sigmaA - c.rho * c.lambdaAtImplosion()) / kKn - c.un) / c.theta;
    EXPECT_NEAR(integ.diameters()[1], dStop, 1e-6 * dStop);
}

/// Bond 1 is lifted to sigma_a late in bond 0's life, where its own thinning at the activation
/// rate lowers its stress faster than the shed load raises it: once switched on it falls
/// straight back. It must then stop (and wait for the next equilibrium), not corrode on below
/// sigma_a; and when bond 0 has imploded and nothing corrodes, the load shed meanwhile has
/// lifted it past sigma_a again, so the integrator asks for an equilibrium instead of reporting
/// quiescence.
TEST(WatchedBonds, BondThatFallsBackAtOnceStopsAndWaitsForAnEquilibrium) {
    // sigma_1 = 0.4 sigma_c + 0.101 sigma_c (1 - (D_0/D0)^2): sigma_a at D_0 = 0.0995 D0, where
    // the shed load lifts it at 0.020 sigma_c r0/D0 and its thinning lowers it at 0.041.
    const LiftedBendingBond c(0.101 * kSigmaC / (0.6 * kSigmaC * area(kD0)));
    DiameterIntegrator integ(c.law, c.bonds, c.model, tightTolerances());
    integ.reinit(0.0, c.bonds.diameter0);
    AdvanceResult r = integ.advance(kInf);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    ASSERT_EQ(r.failures[0].bond, 0u);
    ASSERT_EQ(r.failures[0].limit, FailureLimit::Implosion);
    EXPECT_FALSE(integ.isCorroding(1));
    // Its stress now, at the shed load of bond 0's failure: at or above sigma_a if it stopped
    // when it fell back (corroding on, it would have thinned below).
    const double d1 = integ.diameters()[1];
    EXPECT_GE(c.sigma1(d1, c.lambdaAtImplosion()), c.sigmaA);
    EXPECT_LT(d1, kD0);  // it was switched on for a moment
    r = integ.advance(kInf);
    EXPECT_EQ(r.status, AdvanceStatus::Reequilibrate);
    EXPECT_EQ(r.time, integ.time());
    EXPECT_TRUE(r.triggered.empty());
}

/// The same set-up with bond 1 overloaded in shear by the shed load: a watched bond fails at the
/// closed-form instant, tagged as a mechanical (shear) failure, not stress corrosion.
TEST(WatchedBonds, WatchedBondOverloadedInShearFailsAtTheClosedFormTime) {
    const CorrosionLaw law = makeLaw(20.0, 0.5 * kSigmaC);
    const double tauC = 2e8;
    CorrodingBonds bonds = makeBonds(2, kD0, kSigmaC, tauC);
    bonds.watch = {0, 1};
    const double s0 = 0.6 * kSigmaC;
    LearnedRedistribution model = axialModel({s0, 0.1 * kSigmaC}, kD0);
    model.frozen.us[1] = 0.5 * tauC / kKn;  // tau_1 = tau_c / 2 at the equilibrium
    const double w0 = s0 * area(kD0);
    model.shedWeight = {w0, 0.0};
    const double lambdaStar = 0.36 * w0;  // (D/D0)^2 = 0.64 at failure
    model.rhoTau = {0.0, 0.5 * tauC / lambdaStar};
    model.indexContributors();
    DiameterIntegrator integ(law, bonds, model, tightTolerances());
    integ.reinit(0.0, bonds.diameter0);
    const double rate = law.rate(s0, kSigmaC);
    const double tStar = kD0 * (1.0 - 0.8) / rate;
    const AdvanceResult r = integ.advance(10.0 * tStar);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].bond, 1u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Shear);
    EXPECT_FALSE(r.failures[0].corroding);
    EXPECT_EQ(r.failures[0].cause(), engine::FailureCause::Shear);
    EXPECT_NEAR(r.time, tStar, 1e-6 * tStar);
    EXPECT_NEAR(r.failures[0].tau, tauC, 1e-6 * tauC);
    // Bond 0 keeps corroding after the failure without a restart.
    const AdvanceResult next = integ.advance(1.5 * tStar);
    EXPECT_EQ(next.status, AdvanceStatus::StopTime);
    EXPECT_NEAR(integ.diameters()[0], kD0 - rate * 1.5 * tStar, 1e-8 * kD0);
}

}  // namespace
}  // namespace agedem::corrosion
