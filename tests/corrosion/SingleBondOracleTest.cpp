// Single-bond failure times through the DiameterIntegrator against the oracles (docs/physics.md,
// "Analytic oracles").
#include "SingleBondFixtures.hpp"

#include <agedem/corrosion/DiameterIntegrator.hpp>
#include <agedem/corrosion/Oracles.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>

namespace agedem::corrosion {
namespace {

using namespace testing;

constexpr double kTimeTol = 1e-6;  // relative, required by issue 4

DiameterIntegratorSettings tightSettings(CvodeMethod method = CvodeMethod::BdfDiagonal) {
    DiameterIntegratorSettings s;
    s.method = method;
    s.relTol = 1e-11;  // 1e-10 misses kTimeTol at beta2 = 100 (bending, sigma near sigma_c)
    s.absTolFraction = 1e-15;
    return s;
}

/// Runs one bond to its first event and returns it.
AdvanceResult runToFailure(const CorrosionLaw& law, const CorrodingBonds& bonds,
                           const BondLoadModel& model, const DiameterIntegratorSettings& s,
                           IntegratorStats* stats = nullptr) {
    DiameterIntegrator integ(law, bonds, model, s);
    std::vector<double> d(bonds.diameter0);
    integ.reinit(0.0, d);
    AdvanceResult r = integ.advance(std::numeric_limits<double>::infinity());
    if (stats) *stats = integ.stats();
    for (double di : integ.diameters()) EXPECT_TRUE(std::isfinite(di));
    return r;
}

class ConstantStress : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(ConstantStress, ImplodesAtOracleTime) {
    const auto [beta2, ratio] = GetParam();
    const CorrosionLaw law = makeLaw(beta2);
    const CorrodingBonds bonds = makeBonds(1);
    FrozenDeformation model;  // sigma = kn un, independent of D
    model.resize(1);
    model.assign(0, {ratio * kSigmaC / kKn, 0.0, 0.0, 0.0}, kKn, kKn);
    const AdvanceResult r = runToFailure(law, bonds, model, tightSettings());
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Implosion);
    const double expected = oracle::constantStressTimeToFailure(law, kD0, ratio * kSigmaC, kSigmaC);
    EXPECT_NEAR(r.time, expected, kTimeTol * expected);
    EXPECT_NEAR(r.failures[0].diameter, 0.01 * kD0, 1e-6 * 0.01 * kD0);
}

INSTANTIATE_TEST_SUITE_P(Oracles, ConstantStress,
                         ::testing::Combine(::testing::Values(0.0, 10.0, 40.0, 100.0),
                                            ::testing::Values(0.1, 0.5, 0.95)));

class ConstantLoad : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(ConstantLoad, AxialForceFailsAtQuadratureTime) {
    const auto [beta2, ratio] = GetParam();
    const CorrosionLaw law = makeLaw(beta2);
    const CorrodingBonds bonds = makeBonds(1);
    const double force = axialForceFor(ratio * kSigmaC, kD0);
    FrozenLoad model = singleBondLoad(force);
    IntegratorStats stats;
    const AdvanceResult r = runToFailure(law, bonds, model, tightSettings(), &stats);
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Tension);
    EXPECT_EQ(r.failures[0].cause(), engine::FailureCause::StressCorrosion);
    const double expected = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
    EXPECT_NEAR(r.time, expected, kTimeTol * expected) << "steps " << stats.steps;
    // The root is located in *time* to CVODE's 100 U (|t| + |h|); at high beta2 the final
    // collapse is so fast that D (hence sigma) at that instant is only resolved to ~1e-3.
    EXPECT_GE(r.failures[0].sigma, (1.0 - 1e-9) * kSigmaC);
    EXPECT_LE(r.failures[0].sigma, (1.0 + 1e-3) * kSigmaC);
}

TEST_P(ConstantLoad, BendingMomentFailsAtQuadratureTime) {
    const auto [beta2, ratio] = GetParam();
    const CorrosionLaw law = makeLaw(beta2);
    const CorrodingBonds bonds = makeBonds(1);
    const double moment = bendingMomentFor(ratio * kSigmaC, kD0);
    FrozenLoad model = singleBondLoad(0.0, moment);
    const AdvanceResult r = runToFailure(law, bonds, model, tightSettings());
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Tension);
    const double expected = oracle::bendingMomentTimeToFailure(law, kD0, moment, kSigmaC);
    EXPECT_NEAR(r.time, expected, kTimeTol * expected);
}

TEST_P(ConstantLoad, AdamsFixedPointAgreesToo) {
    const auto [beta2, ratio] = GetParam();
    const CorrosionLaw law = makeLaw(beta2);
    const CorrodingBonds bonds = makeBonds(1);
    const double force = axialForceFor(ratio * kSigmaC, kD0);
    FrozenLoad model = singleBondLoad(force);
    const AdvanceResult r =
        runToFailure(law, bonds, model, tightSettings(CvodeMethod::AdamsFixedPoint));
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    const double expected = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
    EXPECT_NEAR(r.time, expected, kTimeTol * expected);
}

INSTANTIATE_TEST_SUITE_P(Oracles, ConstantLoad,
                         ::testing::Combine(::testing::Values(0.0, 10.0, 20.0, 40.0, 100.0),
                                            ::testing::Values(0.3, 0.5, 0.8, 0.95)));

TEST(CombinedLoad, AxialPlusBendingMatchesGeneralQuadrature) {
    const CorrosionLaw law = makeLaw(25.0);
    const CorrodingBonds bonds = makeBonds(1);
    const double fn = axialForceFor(0.3 * kSigmaC, kD0);
    const double mb = bendingMomentFor(0.4 * kSigmaC, kD0);
    FrozenLoad model = singleBondLoad(fn, mb);
    const AdvanceResult r = runToFailure(law, bonds, model, tightSettings());
    ASSERT_EQ(r.status, AdvanceStatus::Failure);
    const double expected =
        oracle::frozenLoadTimeToFailure(law, kD0, kD0, kSigmaC, kTauC, fn, 0.0, 0.0, mb);
    EXPECT_NEAR(r.time, expected, kTimeTol * expected);
    // The general quadrature agrees with the closed forms in the pure cases.
    const double fOnly =
        oracle::frozenLoadTimeToFailure(law, kD0, kD0, kSigmaC, kTauC, fn, 0, 0, 0);
    const double fClosed = oracle::axialForceTimeToFailure(law, kD0, fn, kSigmaC);
    EXPECT_NEAR(fOnly, fClosed, 1e-10 * fClosed);
}

TEST(CombinedLoad, ShearLimitReportedAsShear) {
    const CorrosionLaw law = makeLaw(20.0);
    const CorrodingBonds bonds = makeBonds(1, kD0, kSigmaC, 500e6);
    FrozenLoad model;
    model.resize(1);
    const double fn = axialForceFor(0.5 * kSigmaC, kD0);
    const double fs = axialForceFor(0.45 * 500e6, kD0);  // tau/tau_c = 0.45 < 0.5 but tau_c lower
    model.assign(0, fn, fs, 0.0, 0.0);
    // tau/tau_c = 0.45 and sigma/sigma_c = 0.5 both grow as 1/D^2: tension reached first.
    AdvanceResult r = runToFailure(law, bonds, model, tightSettings());
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Tension);
    model.assign(0, fn, axialForceFor(0.55 * 500e6, kD0), 0.0, 0.0);
    r = runToFailure(law, bonds, model, tightSettings());
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].limit, FailureLimit::Shear);
    const double expected = oracle::frozenLoadTimeToFailure(
        law, kD0, kD0, kSigmaC, 500e6, fn, axialForceFor(0.55 * 500e6, kD0), 0.0, 0.0);
    EXPECT_NEAR(r.time, expected, kTimeTol * expected);
}

}  // namespace
}  // namespace agedem::corrosion
