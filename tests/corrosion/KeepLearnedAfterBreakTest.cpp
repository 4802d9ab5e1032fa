// Keeping the learned redistribution across a mechanical break (EventClockSettings::
// keepLearnedAfterBreak; docs/physics.md, "Learned redistribution").
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace agedem::corrosion {
namespace {

using test::ClockScene;
using test::LadderRow;

/// The clock block with shear strengths equal to the tensile ones (the block's own are ten
/// times larger, so that shear never governs): redistributed load then breaks bonds in shear
/// while others corrode, and every window with such a break in it is discarded.
LadderRow runShearBlock(std::string name, const ClockSettings& settings, const ClockReport* ref) {
    engine::Simulation sim = ClockScene::block();
    engine::BondStore& bonds = *sim.bonds();
    for (std::size_t b = 0; b < bonds.size(); ++b) bonds.tauC[b] = bonds.sigmaC[b];
    LadderRow out{std::move(name), runClock(sim, ClockScene().law, settings), 0.0};
    if (ref) out.error = test::curveError(out.report, *ref);
    return out;
}

ClockSettings redistribution(double eps, bool keep) {
    ClockSettings s = test::eventSettings(eps);
    s.event.loadModel = LoadModelKind::LearnedRedistribution;
    s.event.keepLearnedAfterBreak = keep;
    return s;
}

/// The default drops what was learned at every discarded window and runs the next interval on
/// frozen deformation at eps x learning_fraction; keeping the learned response keeps the full
/// trigger, so it relaxes less often at the trigger. On this block it is also the more accurate
/// of the two against the tight frozen-deformation reference (docs/throughput.md, on
/// what the default's error there is made of).
TEST(KeepLearnedAfterBreak, RelaxesLessOftenAtTheTriggerAndIsCloserToTheReference) {
    ClockSettings tight = test::eventSettings(0.01);
    tight.event.loadModel = LoadModelKind::FrozenDeformation;
    const LadderRow ref = runShearBlock("frozen-deformation 0.01", tight, nullptr);
    ASSERT_TRUE(ref.report.completed) << ref.report.message;
    const std::vector<LadderRow> rows = {
        runShearBlock("redistribution 0.1", redistribution(0.1, false), &ref.report),
        runShearBlock("0.1 keep learned", redistribution(0.1, true), &ref.report)};
    for (const LadderRow& row : rows) {
        const ClockReport& r = row.report;
        std::printf(
            "%-20s failures %zu, relaxations %zu (trigger %zu), windows learned %zu / "
            "discarded %zu, error %.3e\n",
            row.setting.c_str(), r.failures, r.relaxations, r.relaxationsAtTrigger,
            r.windowsLearned, r.windowsDiscarded, row.error);
        ASSERT_TRUE(r.completed) << row.setting << ": " << r.message;
    }
    const ClockReport& dropped = rows[0].report;
    const ClockReport& kept = rows[1].report;
    // The scene exercises the case: breaks discard windows, and windows are learned to keep.
    ASSERT_GE(dropped.windowsDiscarded, 3u);
    ASSERT_GE(kept.windowsDiscarded, 3u);
    ASSERT_GT(kept.windowsLearned, 0u);
    EXPECT_LT(kept.relaxationsAtTrigger, dropped.relaxationsAtTrigger);
    EXPECT_LT(kept.relaxations, dropped.relaxations);
    // The errors print as about 0.042 (default) and 0.035 (kept): the kept response is the
    // closer one, and 0.06 bounds both with 1.4 and 1.7 of headroom.
    EXPECT_LT(rows[1].error, rows[0].error);
    EXPECT_LT(rows[1].error, 6e-2);
    EXPECT_LT(rows[0].error, 6e-2);
}

}  // namespace
}  // namespace agedem::corrosion
