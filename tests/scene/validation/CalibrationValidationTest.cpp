// Calibration of beta1 and beta2 together (docs/calibration.md) on agedem's own curves, with and
// without noise: a dozen runs each, too long for the unit suite (label validation).
#include "../CalibrationFixtures.hpp"

#include <cstdio>

using namespace agedem::test;

TEST(Calibration, RecoversBeta1AndBeta2WithoutNoise) {
    const CalibrationSpec s =
        spec(generated(kBeta1True, kBeta2True, 3), std::string(kBeta1Bounds) + kBeta2Parameter);
    const SeedFit f = fitSeed(s, 3, 1);
    std::printf(
        "beta1 + beta2, no noise: beta1 = %.6g (true %.6g), beta2 = %.4g (true %.4g), "
        "objective %.3g, %zu runs (%s)\n",
        f.beta1, kBeta1True, f.values.at(0), kBeta2True, f.objective, f.evaluations.size(),
        f.result.c_str());
    EXPECT_NEAR(f.values.at(0), kBeta2True, 1.0);
    EXPECT_NEAR(std::log(f.beta1 / kBeta1True), 0.0, std::log(1.5));
    EXPECT_LE(f.evaluations.size(), 12u);
}

TEST(Calibration, RecoversBeta1AndBeta2WithNoise) {
    const Curve m = noisy(generated(kBeta1True, kBeta2True, 3), 0.03);
    const CalibrationSpec s =
        spec(m, std::string(kBeta1Bounds) + kBeta2Parameter + "method = \"nelder-mead\"\n");
    const SeedFit f = fitSeed(s, 3, 1);
    std::printf(
        "beta1 + beta2, 3 %% noise, Nelder-Mead: beta1 = %.6g, beta2 = %.4g, "
        "objective %.3g, %zu runs\n",
        f.beta1, f.values.at(0), f.objective, f.evaluations.size());
    EXPECT_NEAR(f.values.at(0), kBeta2True, 3.0);
    EXPECT_NEAR(std::log(f.beta1 / kBeta1True), 0.0, std::log(2.0));
    EXPECT_GT(f.objective, 0.005);  // the noise is in the residuals
}
