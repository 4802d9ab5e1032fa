// PSC stepped scheme (docs/physics.md, "PSC step control"): one step, the automatic-step
// estimate, and convergence of the fixed-step scheme to the quadrature oracle as dt shrinks.
#include "SingleBondFixtures.hpp"

#include <agedem/corrosion/Oracles.hpp>
#include <agedem/corrosion/SteppedCorrosion.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

namespace agedem::corrosion {
namespace {

using namespace testing;

TEST(SteppedCorrosion, OneStepFollowsPsc) {
    const CorrosionLaw law = makeLaw(20.0, 0.2 * kSigmaC);
    std::vector<double> radius{10e-6, 10e-6, 10e-6}, radius0(radius);
    const std::vector<double> sigma{0.5 * kSigmaC, 0.1 * kSigmaC, 0.5 * kSigmaC};
    const std::vector<double> sigmaC(3, kSigmaC);
    const std::vector<std::uint8_t> intact{1, 1, 0};
    std::vector<double> beta(3);
    const double dt = 10.0;
    const CorrosionStepOutcome out =
        stepCorrosion(law, dt, radius, radius0, sigma, sigmaC, intact, beta);
    EXPECT_EQ(out.corroded, 1u);
    const double gamma = 1e-11 * std::exp(20.0 * 0.5);
    EXPECT_NEAR(beta[0], (10e-6 - 0.5 * gamma * dt) / 10e-6, 1e-14);
    EXPECT_NEAR(radius[0], 10e-6 - 0.5 * gamma * dt, 1e-18);
    EXPECT_EQ(radius[1], 10e-6);  // below sigma_a: no decay
    EXPECT_EQ(radius[2], 10e-6);  // broken
    EXPECT_EQ(beta[1], 1.0);
    // A huge step implodes the bond (radius clamped at 0, never negative).
    const CorrosionStepOutcome big =
        stepCorrosion(law, 1e12, radius, radius0, sigma, sigmaC, intact, beta);
    ASSERT_EQ(big.imploded.size(), 1u);
    EXPECT_EQ(radius[0], 0.0);
}

TEST(SteppedCorrosion, AutomaticStepEstimate) {
    const CorrosionLaw law0 = makeLaw(0.0);
    const double rb = 0.5 * kD0;
    const double force = axialForceFor(0.5 * kSigmaC, kD0);
    // beta2 = 0: the rate is constant, so the PSC estimate is exact.
    const double exact = oracle::axialForceTimeToFailure(law0, kD0, force, kSigmaC);
    const double est0 =
        pscTimeToFailureEstimate(law0, rb, rb, kSigmaC, kTauC, force, 0.0, 0.0, 0.0);
    EXPECT_NEAR(est0, exact, 1e-12 * exact);
    // beta2 > 0: the rate rises as D falls, so the estimate at the current rate is an upper bound.
    const CorrosionLaw law = makeLaw(20.0);
    const double est = pscTimeToFailureEstimate(law, rb, rb, kSigmaC, kTauC, force, 0, 0, 0);
    EXPECT_GT(est, oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC));
    FrozenLoad loads;
    loads.resize(2);
    loads.assign(0, force, 0, 0, 0);
    loads.assign(1, 2.0 * force, 0, 0, 0);
    const std::vector<double> r{rb, rb}, sc(2, kSigmaC), tc(2, kTauC);
    const std::vector<std::uint8_t> intact{1, 1};
    const double dt = pscAutomaticStep(law, r, r, sc, tc, intact, loads);
    const double est2 = pscTimeToFailureEstimate(law, rb, rb, kSigmaC, kTauC, 2 * force, 0, 0, 0);
    EXPECT_NEAR(dt, 0.25 * std::min(est, est2), 1e-12 * dt);
    const std::vector<std::uint8_t> none{0, 0};
    EXPECT_TRUE(std::isinf(pscAutomaticStep(law, r, r, sc, tc, none, loads)));
}

/// PSC fixed-step loop for one bond under a constant axial force: relax (sigma = F/A at the
/// current radius), break if sigma >= sigma_c, else corrode over dt at constant stress.
double steppedFailureTime(const CorrosionLaw& law, double force, double dt) {
    std::vector<double> radius{0.5 * kD0}, radius0(radius);
    const std::vector<double> sigmaC{kSigmaC};
    const std::vector<std::uint8_t> intact{1};
    std::vector<double> sigma(1);
    double t = 0.0;
    for (long step = 0; step < 100000000; ++step) {
        sigma[0] = force / (std::numbers::pi * radius[0] * radius[0]);
        if (sigma[0] >= kSigmaC) return t;
        const CorrosionStepOutcome out =
            stepCorrosion(law, dt, radius, radius0, sigma, sigmaC, intact);
        t += dt;
        if (!out.imploded.empty()) return t;
    }
    return std::numeric_limits<double>::quiet_NaN();
}

TEST(SteppedCorrosion, FixedStepConvergesFirstOrder) {
    const CorrosionLaw law = makeLaw(20.0);
    const double force = axialForceFor(0.6 * kSigmaC, kD0);
    const double tf = oracle::axialForceTimeToFailure(law, kD0, force, kSigmaC);
    std::vector<double> errors;
    for (int n : {100, 200, 400, 800, 1600, 3200, 6400}) {
        const double t = steppedFailureTime(law, force, tf / n);
        errors.push_back(std::abs(t - tf) / tf);
    }
    std::vector<double> orders;
    for (std::size_t k = 1; k < errors.size(); ++k)
        orders.push_back(std::log2(errors[k - 1] / errors[k]));
    for (std::size_t k = 0; k < errors.size(); ++k)
        std::printf("PSC fixed step dt = tf/%d: rel. error %.3e%s%.2f\n", 100 << k, errors[k],
                    k ? "  order " : " ", k ? orders[k - 1] : 0.0);
    // Forward Euler in Rb at frozen stress plus failure detection at step ends: first order.
    // Individual ratios wobble (detection quantisation), so fit over the whole range.
    const double order =
        std::log2(errors.front() / errors.back()) / (static_cast<double>(errors.size()) - 1.0);
    EXPECT_NEAR(order, 1.0, 0.15);
    EXPECT_LT(errors.back(), 1e-3);
}

}  // namespace
}  // namespace agedem::corrosion
