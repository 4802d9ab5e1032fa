// Both clocks converge to the same convergence curve on a small bonded assembly as their
// settings tighten (issue 4; docs/physics.md, "PSC step control" and "Event clock"), full
// ladders (long: label validation). The unit suite (tests/corrosion/ClockTest.cpp) runs a short
// one against a looser reference.
#include "corrosion/ClockFixtures.hpp"

#include <gtest/gtest.h>

namespace agedem::corrosion {
namespace {

using test::ClockScene;
using test::LadderRow;

void expectDecreasing(const std::vector<LadderRow>& rows) {
    for (std::size_t k = 1; k < rows.size(); ++k)
        EXPECT_LT(rows[k].error, rows[k - 1].error) << rows[k].setting;
}

TEST(ClockConvergence, BothClocksConvergeToTheSameCurve) {
    const double T = ClockScene().settings.endTime;
    // Reference: the event clock at eps = 0.003. Between equilibria CVODE integrates every D to
    // relTol 1e-8, so the event clock's only approximation is the load frozen between
    // re-equilibrations, which vanishes with eps (its ladder falls the steepest); the stepped
    // clock's constant-stress Euler step (docs/physics.md, "PSC step control") converges
    // slower.
    ClockScene ref0;
    ref0.settings = test::eventSettings(0.003);
    const ClockReport ref = ref0.run();
    ASSERT_TRUE(ref.completed) << ref.message;
    std::vector<LadderRow> event, fixed, automatic;
    for (const double eps : {0.1, 0.03, 0.01})
        event.push_back(
            test::ladderRow("event eps " + std::to_string(eps), test::eventSettings(eps), ref));
    for (const int div : {10, 40, 160})
        fixed.push_back(test::ladderRow("stepped dt T/" + std::to_string(div),
                                        test::steppedSettings(T / div), ref));
    for (const double f : {0.25, 0.0625, 0.015625})
        automatic.push_back(test::ladderRow("stepped auto " + std::to_string(f),
                                            test::steppedSettings(0.0, f), ref));
    test::printLadder("event ladder (error vs event eps 0.003)", event);
    test::printLadder("stepped fixed ladder (error vs event eps 0.003)", fixed);
    test::printLadder("stepped automatic ladder (error vs event eps 0.003)", automatic);
    for (const auto& s : ref.samples)
        std::printf("ref t %6.0f conv %.6e failures %zu\n", s.time, s.convergence, s.failures);

    EXPECT_GE(ref.samples.back().failures, 10u);
    for (const auto* ladder : {&event, &fixed, &automatic})
        for (const LadderRow& row : *ladder) {
            EXPECT_TRUE(row.report.completed) << row.setting << ": " << row.report.message;
            EXPECT_GT(row.report.samples.back().failures, 0u) << row.setting;
        }
    expectDecreasing(event);
    expectDecreasing(fixed);
    expectDecreasing(automatic);
    // The event errors are those of the area-fraction trigger ((D/D0)^2 drops by eps): a
    // trigger on D/D_eq would be more accurate at equal eps but re-fires ever faster on dying
    // bonds, at several times the relaxations. The bounds leave about 1.5x headroom over the
    // tightest errors the ladders print.
    EXPECT_LT(event.back().error, 1e-2);
    // The tightest stepped run agrees with the tightest event run (the reference).
    EXPECT_LT(automatic.back().error, 2.5e-2);
    // Fixed steps converge slowly (O(dt / shortest time to failure), and the avalanche makes
    // those short): only the trend is asserted, plus a loose bound.
    EXPECT_LT(fixed.back().error, 0.3);
}

}  // namespace
}  // namespace agedem::corrosion
