// Scene files: parsing, validation messages, the CLI's exit codes, and a small run end to end.
#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/ScenarioBuilder.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <gtest/gtest.h>
#include <agedem/test/SmallScene.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace agedem::scene;
using agedem::test::kSmallScene;
namespace fs = std::filesystem;

namespace {

std::string errorOf(const std::string& text) {
    try {
        parseScenarioText(text, "scene.toml");
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto p = text.find(from);
    if (p == std::string::npos)
        ADD_FAILURE() << "fixture has no " << from;
    else
        text.replace(p, from.size(), to);
    return text;
}

fs::path tempDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("agedem_test_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

}  // namespace

TEST(ScenarioParser, ReadsAValidSceneWithUnitsAndDefaults) {
    const ScenarioSpec s = parseScenarioText(kSmallScene, "scene.toml");
    EXPECT_EQ(s.name, "small");
    EXPECT_EQ(s.geometry.shape, Shape::Box);
    EXPECT_DOUBLE_EQ(s.geometry.size[2], 4e-6);
    ASSERT_TRUE(s.corrosion.has_value());
    EXPECT_DOUBLE_EQ(s.corrosion->beta1, 1e-10);
    EXPECT_FALSE(s.surface.has_value());  // absent effect stays absent
    ASSERT_EQ(s.clock.outputTimes.size(), 5u);
    EXPECT_DOUBLE_EQ(s.clock.outputTimes.front(), 10.0);
    EXPECT_DOUBLE_EQ(s.clock.outputTimes.back(), 1000.0);
    EXPECT_NEAR(s.clock.outputTimes[2], 100.0, 1e-9);  // log-spaced
    EXPECT_EQ(s.clock.stepped.relaxBlock, 500);        // PSC's relaxation unless asked for agedem's
    const ScenarioSpec fast = parseScenarioText(
        replaced(kSmallScene, "eps = 0.1", "eps = 0.1\nrelax_block = 0"), "scene.toml");
    EXPECT_EQ(fast.clock.stepped.relaxBlock, 0);
}

TEST(ScenarioParser, ErrorsNameTheFileAndTheKey) {
    EXPECT_NE(errorOf(replaced(kSmallScene, "[bonds]", "[bonds]\ncolour = 3"))
                  .find("scene.toml: bonds.colour: unknown key"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "force = 1e-4", "force = -1.0"))
                  .find("scene.toml: platen.force: must be > 0"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "beta2 = 20.0", "beta2 = \"high\""))
                  .find("corrosion.beta2: must be a number"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "shape = \"box\"", "shape = \"torus\""))
                  .find("geometry.shape: must be one of"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "[geometry]", "porosity = 2\n[geometry]"))
                  .find("porosity: unknown key"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "schema_version = 1", "schema_version = 7"))
                  .find("schema_version: unsupported version 7"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "end_time = 1000.0", "end_time = 1.0"))
                  .find("output.first_time"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "[platen]\nforce = 1e-4", "")).find("platen"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kSmallScene, "eps = 0.1", "eps = 0.1\nrelax_block = -5"))
                  .find("scene.toml: clock.relax_block"),
              std::string::npos);
    // A failure window of the whole elapsed time or more would hold every failure to the next
    // output: [0, 1) only.
    for (const char* w : {"failure_window = 1.0", "failure_window = -0.01"})
        EXPECT_NE(errorOf(replaced(kSmallScene, "eps = 0.1", std::string("eps = 0.1\n") + w))
                      .find("scene.toml: clock.failure_window: must be in [0, 1)"),
                  std::string::npos)
            << w;
    EXPECT_DOUBLE_EQ(
        parseScenarioText(replaced(kSmallScene, "eps = 0.1", "eps = 0.1\nfailure_window = 0.02"),
                          "scene.toml")
            .clock.event.failureWindow,
        0.02);
    EXPECT_NE(errorOf(replaced(kSmallScene, "eps = 0.1", "eps = 0.1\nkeep_learned_after_break = 1"))
                  .find("scene.toml: clock.keep_learned_after_break"),
              std::string::npos);
    EXPECT_FALSE(parseScenarioText(kSmallScene, "scene.toml").clock.event.keepLearnedAfterBreak);
    EXPECT_TRUE(parseScenarioText(replaced(kSmallScene, "eps = 0.1",
                                           "eps = 0.1\nkeep_learned_after_break = true"),
                                  "scene.toml")
                    .clock.event.keepLearnedAfterBreak);
    // A negative activation stress (corrosion in compression) only when asked for explicitly.
    EXPECT_NE(errorOf(replaced(kSmallScene, "activation_stress = 2e6", "activation_stress = -2e6"))
                  .find("scene.toml: corrosion.activation_stress: must be >= 0"),
              std::string::npos);
    EXPECT_EQ(errorOf(replaced(kSmallScene, "activation_stress = 2e6",
                               "activation_stress = -2e6\nallow_negative_activation = true")),
              "");
    // Malformed TOML: one line with the file and line number.
    const std::string m = errorOf(replaced(kSmallScene, "[clock]", "[clock"));
    EXPECT_NE(m.find("scene.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("malformed TOML"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

TEST(ScenarioParser, MissingFileIsReported) {
    try {
        parseScenarioFile("/nonexistent/scene.toml");
        FAIL();
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.toml: cannot open"),
                  std::string::npos);
    }
}

TEST(ScenarioCli, BadInputExitsWithTwoAndDestroysNothing) {
    const fs::path dir = tempDir("cli");
    const fs::path out = dir / "out";
    fs::create_directories(out);
    {
        std::ofstream(out / "convergence.csv") << "earlier results\n";
        std::ofstream(dir / "bad.toml") << replaced(
            kSmallScene, "[output]", "[output]\ndir = \"" + out.string() + "\"\nspeed = 1");
    }
    const std::string cmd = std::string(AGEDEM_BINARY_DIR) + "/agedem " +
                            (dir / "bad.toml").string() + " > " + (dir / "log.txt").string() +
                            " 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2);
    std::ifstream log(dir / "log.txt");
    std::stringstream ss;
    ss << log.rdbuf();
    EXPECT_NE(ss.str().find("output.speed: unknown key"), std::string::npos) << ss.str();
    std::ifstream kept(out / "convergence.csv");
    std::string line;
    std::getline(kept, line);
    EXPECT_EQ(line, "earlier results");
    // A missing scene file is bad input too.
    const std::string missing = std::string(AGEDEM_BINARY_DIR) + "/agedem " +
                                (dir / "none.toml").string() + " > /dev/null 2>&1";
    const int st2 = std::system(missing.c_str());
    EXPECT_EQ(WEXITSTATUS(st2), 2);
    // An output directory that cannot be created (under a regular file: even root cannot) is
    // bad input, reported before any work (a scene and a grain test alike).
    std::ofstream(dir / "good.toml") << kSmallScene;
    for (const fs::path& scene :
         {dir / "good.toml", fs::path(AGEDEM_SHIPPED_SCENES_DIR) / "quick" / "testB.toml"}) {
        const std::string unwritable =
            std::string(AGEDEM_BINARY_DIR) + "/agedem run " + scene.string() + " --out " +
            (dir / "log.txt" / "sub").string() + " > " + (dir / "log2.txt").string() + " 2>&1";
        const int st3 = std::system(unwritable.c_str());
        EXPECT_EQ(WEXITSTATUS(st3), 2) << scene;
        std::ifstream log2(dir / "log2.txt");
        std::stringstream s2;
        s2 << log2.rdbuf();
        const std::string msg = s2.str();
        EXPECT_NE(msg.find("output directory is not writable"), std::string::npos) << msg;
        EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
    }
}

TEST(ScenarioRun, SmallSceneRunsAndWritesOutputs) {
    const ScenarioSpec spec = parseScenarioText(kSmallScene, "small.toml");
    const RunResult run = runScene(spec);
    ASSERT_TRUE(run.clock.completed) << run.clock.message;
    ASSERT_EQ(run.clock.samples.size(), 6u);  // t = 0 plus five output times
    for (std::size_t k = 1; k < run.clock.samples.size(); ++k) {
        EXPECT_GE(run.clock.samples[k].failures, run.clock.samples[k - 1].failures);
        EXPECT_TRUE(std::isfinite(run.clock.samples[k].convergence));
    }
    EXPECT_LE(run.clock.worstServoError, spec.platen.tolerance);
    EXPECT_GT(run.failures.size(), 0u);                    // corrosion broke bonds
    EXPECT_GT(run.clock.samples.back().convergence, 0.0);  // and the platens approached
    const fs::path dir = tempDir("run");
    writeRunOutputs(spec, run, dir);
    for (const char* f : {"convergence.csv", "failures.csv", "summary.json"}) {
        EXPECT_TRUE(fs::exists(dir / f)) << f;
        EXPECT_FALSE(fs::exists(dir / (std::string(f) + ".tmp"))) << f;
    }
    // Deterministic: the same scene gives the same curve.
    const RunResult again = runScene(spec);
    ASSERT_EQ(again.clock.samples.size(), run.clock.samples.size());
    for (std::size_t k = 0; k < run.clock.samples.size(); ++k)
        EXPECT_EQ(again.clock.samples[k].convergence, run.clock.samples[k].convergence);
}

TEST(ScenarioRun, SharedLoadApplicationGivesTheSeparateRunBitForBit) {
    const ScenarioSpec spec = parseScenarioText(kSmallScene, "small.toml");
    const LoadedScene loaded = applyLoad(spec);
    ASSERT_TRUE(loaded.converged) << loaded.message;
    for (const auto kind :
         {agedem::corrosion::ClockKind::Event, agedem::corrosion::ClockKind::Stepped}) {
        ScenarioSpec s = spec;
        s.clock.kind = kind;
        const RunResult separate = runScene(s);
        // Twice from the same loaded scene: the copy leaves the shared state untouched.
        for (int pass = 0; pass < 2; ++pass) {
            const RunResult shared = runFromLoaded(loaded, *s.corrosion, s.clock);
            ASSERT_EQ(shared.clock.samples.size(), separate.clock.samples.size());
            for (std::size_t k = 0; k < shared.clock.samples.size(); ++k)
                EXPECT_EQ(shared.clock.samples[k].convergence,
                          separate.clock.samples[k].convergence);
            EXPECT_EQ(shared.clock.relaxations, separate.clock.relaxations);
            EXPECT_EQ(shared.clock.relaxCycles, separate.clock.relaxCycles);
            EXPECT_EQ(shared.failures.size(), separate.failures.size());
            EXPECT_EQ(shared.clock.loadApplicationFailures, separate.clock.loadApplicationFailures);
        }
    }
    // The shared equilibrium holds only for the criterion it was reached with.
    ScenarioSpec looser = spec;
    looser.clock.relax.ratio *= 10.0;
    EXPECT_THROW(runFromLoaded(loaded, *looser.corrosion, looser.clock),
                 agedem::engine::ParameterError);
}

TEST(ScenarioRun, SceneWithoutCorrosionRunsNoClock) {
    std::string text = kSmallScene;
    text = text.substr(0, text.find("[corrosion]"));
    const ScenarioSpec spec = parseScenarioText(text, "static.toml");
    EXPECT_FALSE(spec.corrosion.has_value());
    const RunResult run = runScene(spec);
    EXPECT_TRUE(run.clock.completed) << run.clock.message;
    EXPECT_EQ(run.clock.relaxations, 0u);
    EXPECT_EQ(run.clock.integrator.sessions, 0);  // no ODE solver was ever created
    EXPECT_EQ(run.clock.samples.size(), 1u);
}

TEST(ScenarioRun, LoadApplicationTravelIsThePlatenApproachBeforeTheCurve) {
    // The platen starts touching the highest particle at zero force (BuildReport::topZ) and
    // travels until the load is carried; the convergence curve starts at that equilibrium.
    std::string staticText = kSmallScene;
    staticText = staticText.substr(0, staticText.find("[corrosion]"));
    const RunResult loadOnly = runScene(parseScenarioText(staticText, "static.toml"));
    ASSERT_TRUE(loadOnly.clock.completed) << loadOnly.clock.message;
    ASSERT_TRUE(std::isfinite(loadOnly.loadApplicationTravel));
    EXPECT_GT(loadOnly.loadApplicationTravel, 0.0);

    // The clock's own load application is the same relaxation from the same state: the same
    // travel, and none of the creep that follows it.
    const ScenarioSpec spec = parseScenarioText(kSmallScene, "small.toml");
    BuiltScene scene = buildScene(spec);
    const agedem::corrosion::ClockReport clock =
        agedem::corrosion::runClock(scene.sim, *spec.corrosion, spec.clock);
    ASSERT_TRUE(clock.completed) << clock.message;
    const double travel = loadApplicationTravel(scene.report, clock);
    EXPECT_EQ(travel, loadOnly.loadApplicationTravel);
    const double creep = clock.samples.back().convergence;
    ASSERT_GT(creep, 0.0);
    // Origin and sign: load application plus creep is the platen's whole approach from its
    // starting position (the builder's platen faces -z).
    const double approach = scene.report.topZ - scene.sim.wall(scene.sim.servo().wall).point.z();
    EXPECT_NEAR(travel + creep, approach, 1e-12 * approach);
    EXPECT_EQ(runScene(spec).loadApplicationTravel, travel);  // runScene reports the same

    // A stiffening contact network: twice the load travels further, but less than twice as
    // far (more particles take the platen as it descends, none let go at this load).
    const RunResult twice = runScene(
        parseScenarioText(replaced(staticText, "force = 1e-4", "force = 2e-4"), "static2.toml"));
    ASSERT_TRUE(twice.clock.completed) << twice.clock.message;
    EXPECT_EQ(twice.failures.size(), 0u);
    EXPECT_GT(twice.loadApplicationTravel, loadOnly.loadApplicationTravel);
    EXPECT_LE(twice.loadApplicationTravel, 2.0 * loadOnly.loadApplicationTravel);
}

TEST(ScenarioRun, ClockWithoutCorrosionIsRejected) {
    std::string text = kSmallScene;
    const auto a = text.find("[corrosion]"), b = text.find("[clock]");
    text.erase(a, b - a);
    EXPECT_NE(errorOf(text).find("clock: a [clock] needs a [corrosion] table"), std::string::npos);
}

TEST(ScenarioBuild, ContactsOnlyWithAContactsTable) {
    const auto has = [](const agedem::engine::Simulation& sim, const std::string& effect) {
        const auto e = sim.effects();
        return std::find(e.begin(), e.end(), effect) != e.end();
    };
    const BuiltScene with = buildScene(parseScenarioText(kSmallScene, "with.toml"));
    EXPECT_TRUE(has(with.sim, "contacts"));
    const ScenarioSpec bare =
        parseScenarioText(replaced(kSmallScene, "[contacts]\n", ""), "bare.toml");
    EXPECT_FALSE(bare.contacts.has_value());
    const BuiltScene without = buildScene(bare);
    EXPECT_FALSE(has(without.sim, "contacts"));
    EXPECT_TRUE(has(without.sim, "walls"));  // the base and the platen still hold the sample
    EXPECT_TRUE(has(without.sim, "bonds"));
}

TEST(ScenarioParser, RelaxMethodIsDampedUnlessAskedForImplicit) {
    const ScenarioSpec damped = parseScenarioText(kSmallScene, "scene.toml");
    EXPECT_EQ(damped.relax.method, agedem::engine::EquilibriumMethod::DampedRelaxation);
    const ScenarioSpec implicit =
        parseScenarioText(replaced(kSmallScene, "[platen]",
                                   "[relax]\nmethod = \"implicit\"\nkind = \"max\"\n[platen]"),
                          "scene.toml");
    EXPECT_EQ(implicit.relax.method, agedem::engine::EquilibriumMethod::Implicit);
    EXPECT_EQ(implicit.clock.relax.method, agedem::engine::EquilibriumMethod::Implicit);
    EXPECT_NE(errorOf(replaced(kSmallScene, "[platen]", "[relax]\nmethod = \"newton\"\n[platen]"))
                  .find("scene.toml: relax.method: must be one of"),
              std::string::npos);
}

TEST(ScenarioRun, ImplicitEquilibriumRunsTheEventClockLikeDampedRelaxation) {
    // The same scene with both equilibrium methods at the size-independent criterion: the
    // implicit runs need no damped cycles and end on nearly the same curve (frictional contacts
    // make equilibria path-dependent, so the failure sequence may differ slightly).
    const std::string base =
        replaced(kSmallScene, "[platen]", "[relax]\nkind = \"max\"\nratio = 1e-5\n[platen]");
    const ScenarioSpec d = parseScenarioText(base, "scene.toml");
    const ScenarioSpec i = parseScenarioText(
        replaced(base, "ratio = 1e-5", "ratio = 1e-5\nmethod = \"implicit\""), "scene.toml");
    const RunResult rd = runScene(d), ri = runScene(i);
    ASSERT_TRUE(rd.clock.completed && ri.clock.completed) << ri.clock.message;
    const double cd = rd.clock.samples.back().convergence, ci = ri.clock.samples.back().convergence;
    std::printf(
        "final convergence damped %.6e implicit %.6e; failures %zu vs %zu; cycles %ld vs %ld\n", cd,
        ci, rd.failures.size(), ri.failures.size(), rd.clock.relaxCycles, ri.clock.relaxCycles);
    EXPECT_NEAR(ci, cd, 0.05 * std::abs(cd));
    EXPECT_EQ(ri.clock.relaxCycles, 0);
}
