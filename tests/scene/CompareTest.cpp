// `agedem compare` (scene/Compare.hpp): the reference is converged in both knobs, the clock
// setting and the equilibrium tolerance, and every run's error splits into the part each causes.
// On the tiny block (tests/data/sweep-block.toml), quick ladder:
// * the reference relaxes to 1/100 of the scene's ratio and servo tolerance, max criterion;
// * the relaxation ladder is the reference clock at looser tolerances, so its clock part is
//   zero and its whole error is the tolerance's;
// * every clock-ladder run at the scene's tolerance carries that tolerance's error as its
//   relaxation part, and its clock part is measured against the reference clock at the same
//   tolerance; the parts bound the whole error (triangle inequality, up to the normalisation);
// * a tolerance ten times looser than the scene's costs more accuracy than the scene's.
#include <agedem/scene/Compare.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace agedem::scene {
namespace {

namespace fs = std::filesystem;

const fs::path kData = AGEDEM_SHARED_TEST_DATA_DIR;

TEST(Compare, TheReferenceIsConvergedInBothKnobsAndTheErrorNamesEachPart) {
    const ScenarioSpec spec = sceneWithOverrides(
        readSceneSource(kData / "sweep-block.toml"),
        {{"relax.kind", std::string("max")}, {"relax.ratio", 1e-4}, {"platen.tolerance", 1e-3}},
        "compare test");
    const fs::path out = fs::path(AGEDEM_BINARY_DIR) / "test-output" / "compare-test";
    fs::remove_all(out);
    const Comparison c = runComparison(spec, true, out);

    const LadderRun& ref = c.ladder.front();
    ASSERT_EQ(ref.clock, "reference");
    EXPECT_EQ(ref.tolerance.relax.kind, engine::RatioKind::Max);
    EXPECT_DOUBLE_EQ(ref.tolerance.relax.ratio, 1e-6);
    EXPECT_DOUBLE_EQ(ref.tolerance.servoTolerance, 1e-5);
    EXPECT_EQ(ref.maxConvergenceError, 0.0);

    const LadderRun* atScene = nullptr;
    const LadderRun* loose = nullptr;
    for (const LadderRun& r : c.ladder) {
        ASSERT_TRUE(r.result.clock.completed) << r.setting << ": " << r.result.clock.message;
        if (r.clock != "relax") continue;
        // The reference clock at another tolerance: no clock part, all of it the tolerance's.
        EXPECT_EQ(r.clockError, 0.0) << r.setting;
        EXPECT_EQ(r.relaxError, r.maxConvergenceError) << r.setting;
        if (r.tolerance.relax.ratio == 1e-4 && r.tolerance.servoTolerance == 1e-3) atScene = &r;
        if (r.tolerance.relax.ratio == 1e-3 && r.tolerance.servoTolerance == 1e-2) loose = &r;
    }
    ASSERT_NE(atScene, nullptr) << "the scene's own tolerance must be on the relaxation ladder";
    ASSERT_NE(loose, nullptr) << "a tolerance 10x looser than the scene's";
    // Ten times looser costs accuracy: the tolerance knob is not converged there, and the
    // ladder shows it (a tolerance that changed nothing would make the ladder meaningless).
    EXPECT_GT(loose->maxConvergenceError, atScene->maxConvergenceError);
    EXPECT_GT(loose->maxConvergenceError, 0.0);

    std::size_t clockRuns = 0;
    for (const LadderRun& r : c.ladder) {
        if (r.clock != "event" && r.clock != "stepped") continue;
        ++clockRuns;
        EXPECT_TRUE(r.tolerance == atScene->tolerance) << r.setting;
        EXPECT_EQ(r.relaxError, atScene->maxConvergenceError) << r.setting;
        // |run - ref| <= |run - refAtScene| + |refAtScene - ref|; the clock part is normalised
        // by the reference clock at the scene's tolerance instead of the reference, whose
        // final convergences differ by the relaxation part at most.
        const double slack = 1.0 + atScene->maxConvergenceError;
        EXPECT_LE(r.maxConvergenceError, r.relaxError + r.clockError * slack + 1e-12) << r.setting;
        std::printf("%-8s %-44s error %.3g = relax %.3g + clock %.3g\n", r.clock.c_str(),
                    r.setting.c_str(), r.maxConvergenceError, r.relaxError, r.clockError);
    }
    EXPECT_GE(clockRuns, 5u);
    std::printf("relaxation ladder: 10x looser %.3g, scene's %.3g (of the final convergence)\n",
                loose->maxConvergenceError, atScene->maxConvergenceError);

    // The table carries both parts and the tolerance of each run.
    std::ifstream csv(out / "comparison.csv");
    std::string header;
    std::getline(csv, header);
    for (const char* column :
         {"relax_error", "clock_error", "relax_kind", "relax_ratio", "servo_tolerance"})
        EXPECT_NE(header.find(column), std::string::npos) << column << " in " << header;
}

TEST(Compare, TheReferenceClockSurvivesImplosionsAtATightTolerance) {
    // The reference's clock (frozen deformation, small trigger, rtol 1e-10) on the tiny block:
    // an imploded bond stays in CVODE's system as a dummy with its rate at failure, a kink in its
    // history where its diameter is smallest. Unless its error weight is relaxed at the failure
    // (DiameterIntegrator: spent bonds), CVODE's error test fails repeatedly right after the
    // first implosion at this rtol and the run stops with CV_ERR_FAILURE.
    const ScenarioSpec spec =
        sceneWithOverrides(readSceneSource(kData / "sweep-block.toml"),
                           {{"clock.load_model", std::string("frozen-deformation")},
                            {"clock.eps", 0.01},
                            {"clock.rel_tol", 1e-10}},
                           "compare test");
    const RunResult run = runScene(spec);
    ASSERT_TRUE(run.clock.completed) << run.clock.message;
    std::size_t implosions = 0;
    for (const auto& f : run.failures) implosions += f.cause == engine::FailureCause::Implosion;
    EXPECT_GE(implosions, 2u) << "the run must go on past implosions to test anything";
}

}  // namespace
}  // namespace agedem::scene
