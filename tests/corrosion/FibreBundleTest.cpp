// Fibre bundle with equal load sharing (ELS), a pure corrosion-level model: N fibres share a
// constant total force F among the intact ones; each fibre's stress is its share over its area
// (FrozenLoad, Fn = F/k); after each failure the load is redistributed (the "relaxation" of a
// bundle) and the integrator re-initialised (Kun et al.; docs/physics.md, "Analytic oracles").
#include "SingleBondFixtures.hpp"

#include <agedem/corrosion/DiameterIntegrator.hpp>
#include <agedem/corrosion/Oracles.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace agedem::corrosion {
namespace {

using namespace testing;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct BundleRun {
    std::vector<double> failureTime;  ///< per fibre, s
    std::vector<std::size_t> bursts;  ///< sizes of groups failing at one instant
};

/// Runs the ELS bundle to complete failure through the DiameterIntegrator.
BundleRun runBundle(const CorrosionLaw& law, CorrodingBonds bonds, double totalForce) {
    const std::size_t n = bonds.size();
    FrozenLoad model;
    model.resize(n);
    auto share = [&] {
        const auto k = static_cast<double>(std::count(bonds.intact.begin(), bonds.intact.end(), 1));
        for (std::size_t i = 0; i < n; ++i) model.fn[i] = bonds.intact[i] ? totalForce / k : 0.0;
    };
    share();
    DiameterIntegratorSettings s;
    s.relTol = 1e-11;
    s.absTolFraction = 1e-15;
    DiameterIntegrator integ(law, bonds, model, s);
    integ.reinit(0.0, bonds.diameter0);
    BundleRun run;
    run.failureTime.assign(n, kInf);
    std::vector<double> prev(bonds.diameter0);
    double last = 0.0;
    std::size_t broken = 0;
    while (broken < n) {
        const AdvanceResult r = integ.advance(kInf);
        EXPECT_EQ(r.status, AdvanceStatus::Failure);
        if (r.status != AdvanceStatus::Failure) break;
        EXPECT_GE(r.time, last);
        for (std::size_t i = 0; i < n; ++i) {
            EXPECT_TRUE(std::isfinite(integ.diameters()[i]));
            EXPECT_LE(integ.diameters()[i], prev[i]);
            prev[i] = integ.diameters()[i];
        }
        if (!run.bursts.empty() && r.time == last) {
            run.bursts.back() += r.failures.size();  // avalanche continues at the same instant
        } else {
            run.bursts.push_back(r.failures.size());
        }
        last = r.time;
        for (const CorrosionFailure& f : r.failures) {
            EXPECT_TRUE(bonds.intact[f.bond]);
            bonds.intact[f.bond] = 0;
            run.failureTime[f.bond] = r.time;
            ++broken;
        }
        if (broken == n) break;
        share();  // ELS redistribution
        std::vector<double> d(integ.diameters().begin(), integ.diameters().end());
        integ.reinit(r.time, d);
    }
    return run;
}

TEST(FibreBundle, IdenticalFibresFailInOneBurstAtOracleTime) {
    const std::size_t n = 64;
    const CorrosionLaw law = makeLaw(20.0);
    const double force = static_cast<double>(n) * axialForceFor(0.6 * kSigmaC, kD0);
    const BundleRun run = runBundle(law, makeBonds(n), force);
    // All fibres carry F/N and corrode identically: one interval, one burst of N.
    ASSERT_EQ(run.bursts.size(), 1u);
    EXPECT_EQ(run.bursts[0], n);
    const double tf =
        oracle::axialForceTimeToFailure(law, kD0, force / static_cast<double>(n), kSigmaC);
    for (double t : run.failureTime) EXPECT_NEAR(t, tf, 1e-6 * tf);
}

/// Closed form for ELS with random strengths and a stress-independent rate (beta2 = 0, sigma_a
/// <= 0): every intact fibre has D(t) = D0 - beta1 t. With strengths sorted s_1 <= ... <= s_N
/// and m fibres broken, k = N - m carry F/k and the weakest intact one fails when
/// 4F/(k pi D^2) = s_{m+1}, i.e. at D*_m = sqrt(4F/(k pi s_{m+1})). Summing the intervals:
/// T_{m+1} = max(T_m, (D0 - D*_m)/beta1), T_0 = 0 (equal T = an avalanche).
std::vector<double> elsClosedForm(const CorrosionLaw& law, std::vector<double> strengths,
                                  double force, double d0) {
    std::sort(strengths.begin(), strengths.end());
    const std::size_t n = strengths.size();
    std::vector<double> t(n);
    double tPrev = 0.0;
    for (std::size_t m = 0; m < n; ++m) {
        const double k = static_cast<double>(n - m);
        const double dStar = std::sqrt(4.0 * force / (k * std::numbers::pi * strengths[m]));
        tPrev = std::max(tPrev, (d0 - dStar) / law.beta1);
        t[m] = tPrev;
    }
    return t;
}

TEST(FibreBundle, RandomStrengthsMatchSummedIntervals) {
    const std::size_t n = 100;
    // sigma_a just below 0: every fibre corrodes from t = 0 (a deliberate negative value).
    CorrosionLaw law = makeLaw(0.0, -1.0);
    law.allowNegativeActivation = true;
    std::mt19937_64 rng(42);
    std::normal_distribution<double> strength(kSigmaC, 0.2 * kSigmaC);
    CorrodingBonds bonds = makeBonds(n);
    for (double& s : bonds.sigmaC) s = std::max(0.2 * kSigmaC, strength(rng));
    const double force = static_cast<double>(n) * axialForceFor(0.25 * kSigmaC, kD0);
    const std::vector<double> expected = elsClosedForm(law, bonds.sigmaC, force, kD0);
    const BundleRun run = runBundle(law, bonds, force);
    std::vector<double> got = run.failureTime;
    std::sort(got.begin(), got.end());
    const double scale = expected.back();
    for (std::size_t m = 0; m < n; ++m)
        EXPECT_NEAR(got[m], expected[m], 1e-6 * std::max(expected[m], 1e-3 * scale)) << m;
    // Burst structure: the same avalanche sizes as the closed form.
    std::vector<std::size_t> bursts;
    for (std::size_t m = 0; m < n; ++m) {
        if (m > 0 && expected[m] == expected[m - 1]) {
            ++bursts.back();
        } else {
            bursts.push_back(1);
        }
    }
    EXPECT_EQ(run.bursts, bursts);
    EXPECT_GT(run.bursts.back(), 1u);  // the bundle ends in a final avalanche
}

TEST(FibreBundle, RandomStrengthsWithStressSensitiveRateStayConsistent) {
    const std::size_t n = 200;
    const CorrosionLaw law = makeLaw(30.0, 0.05 * kSigmaC);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> strength(kSigmaC, 0.25 * kSigmaC);
    CorrodingBonds bonds = makeBonds(n);
    for (double& s : bonds.sigmaC) s = std::max(0.2 * kSigmaC, strength(rng));
    const double force = static_cast<double>(n) * axialForceFor(0.3 * kSigmaC, kD0);
    const BundleRun run = runBundle(law, bonds, force);
    std::size_t total = 0;
    for (std::size_t b : run.bursts) {
        EXPECT_GE(b, 1u);
        total += b;
    }
    EXPECT_EQ(total, n);
    for (double t : run.failureTime) EXPECT_TRUE(std::isfinite(t));
    // The weakest fibre (largest sigma/sigma_c, fastest rate) cannot outlive the strongest.
    const auto weakest =
        std::min_element(bonds.sigmaC.begin(), bonds.sigmaC.end()) - bonds.sigmaC.begin();
    const auto strongest =
        std::max_element(bonds.sigmaC.begin(), bonds.sigmaC.end()) - bonds.sigmaC.begin();
    EXPECT_LE(run.failureTime[static_cast<std::size_t>(weakest)],
              run.failureTime[static_cast<std::size_t>(strongest)]);
    EXPECT_GT(run.bursts.size(), 1u);
}

}  // namespace
}  // namespace agedem::corrosion
