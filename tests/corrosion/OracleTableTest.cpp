// The dimensionless constant-force integral against the table of docs/physics.md, "Analytic
// oracles", and the sign convention: t_f = (D_f/beta1) Integral_1^x0 exp(-beta2/x^2) dx follows
// from dt = -dD/rate.
#include "SingleBondFixtures.hpp"

#include <agedem/corrosion/Oracles.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace agedem::corrosion {
namespace {

using namespace testing;

/// Composite Simpson of exp(-beta2/x^p) on [1, x0], scaled by the maximum at x0 (independent
/// of the Gauss-Kronrod oracle).
double simpson(double beta2, double p, double x0, int intervals) {
    const double h = (x0 - 1.0) / intervals;
    const double top = beta2 / std::pow(x0, p);
    double sum = 0.0;
    for (int k = 0; k <= intervals; ++k) {
        const double x = 1.0 + k * h;
        const double w = (k == 0 || k == intervals) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        sum += w * std::exp(top - beta2 / std::pow(x, p));
    }
    return std::exp(-top) * sum * h / 3.0;
}

TEST(OracleTable, AxialIntegralReproducesPhysicsTable) {
    const std::array<double, 3> beta2s{10.0, 20.0, 40.0};
    const std::array<double, 5> ratios{0.5, 0.7, 0.8, 0.9, 0.95};
    // docs/physics.md, "Analytic oracles" (Simpson, 2e5 intervals), 4 significant digits.
    const double table[3][5] = {{7.528e-4, 6.326e-5, 1.803e-5, 4.275e-6, 1.535e-6},
                                {2.819e-6, 3.219e-8, 3.563e-9, 3.651e-10, 9.259e-11},
                                {6.799e-11, 1.403e-14, 2.115e-16, 3.212e-18, 3.568e-19}};
    for (std::size_t b = 0; b < 3; ++b) {
        for (std::size_t r = 0; r < 5; ++r) {
            const double value = oracle::axialForceIntegral(beta2s[b], ratios[r]);
            EXPECT_NEAR(value / table[b][r], 1.0, 1e-3)
                << "beta2 " << beta2s[b] << " s0/sc " << ratios[r] << " got " << value;
            // Independent Simpson agrees to ~1e-10.
            const double s = simpson(beta2s[b], 2.0, std::sqrt(1.0 / ratios[r]), 200000);
            EXPECT_NEAR(value / s, 1.0, 1e-10);
        }
    }
}

TEST(OracleTable, PositiveExponentDoesNotReproduceTable) {
    // exp(+beta2/x^2) (the sign of the rate itself) gives values > 1: the table is the 1/rate
    // integral, exp(-beta2/x^2).
    const double wrong = simpson(-10.0, 2.0, std::sqrt(2.0), 20000);
    EXPECT_GT(wrong, 1.0);
    EXPECT_NEAR(oracle::axialForceIntegral(10.0, 0.5), 7.528e-4, 1e-7);
}

TEST(OracleTable, BendingIntegralMatchesSimpson) {
    for (double beta2 : {10.0, 40.0, 100.0}) {
        for (double ratio : {0.3, 0.5, 0.9}) {
            const double value = oracle::bendingMomentIntegral(beta2, ratio);
            const double s = simpson(beta2, 3.0, std::cbrt(1.0 / ratio), 200000);
            EXPECT_NEAR(value / s, 1.0, 1e-9) << beta2 << " " << ratio;
            EXPECT_TRUE(std::isfinite(value));
            EXPECT_GT(value, 0.0);
        }
    }
}

TEST(OracleTable, ConstantStressIsTheStaticFatigueLine) {
    // ln t_f linear in sigma/sigma_c with slope -beta2 (docs/physics.md, "Analytic oracles").
    const CorrosionLaw law = makeLaw(30.0);
    const double t1 = oracle::constantStressTimeToFailure(law, kD0, 0.4 * kSigmaC, kSigmaC);
    const double t2 = oracle::constantStressTimeToFailure(law, kD0, 0.6 * kSigmaC, kSigmaC);
    EXPECT_NEAR((std::log(t2) - std::log(t1)) / 0.2, -30.0, 1e-9);
    EXPECT_NEAR(t1, kD0 * 0.99 / (1e-11 * std::exp(12.0)), 1e-9 * t1);
    EXPECT_EQ(oracle::constantStressTimeToFailure(law, kD0, kSigmaC, kSigmaC), 0.0);
    const CorrosionLaw gated = makeLaw(30.0, 0.5 * kSigmaC);
    EXPECT_TRUE(
        std::isinf(oracle::constantStressTimeToFailure(gated, kD0, 0.4 * kSigmaC, kSigmaC)));
}

}  // namespace
}  // namespace agedem::corrosion
