// Sweeps (docs/calibration.md, "Sweeps"): dotted-key overrides reach the scenario parser, bad
// sweep files are one-line errors before anything is written, and a sweep's table is the
// table of its variants run one by one.
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>
#include <agedem/scene/Sweep.hpp>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace agedem::scene;
namespace fs = std::filesystem;

namespace {

const fs::path kData = AGEDEM_SHARED_TEST_DATA_DIR;
const fs::path kBase = kData / "sweep-block.toml";

/// A sweep file written next to the base scene's copy in a scratch directory.
fs::path scratch(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / "agedem_sweep_test" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy_file(kBase, dir / "sweep-block.toml");
    return dir;
}

SweepSpec parse(const std::string& body, const fs::path& dir) {
    const std::string text = "schema_version = 1\nscene = \"sweep-block.toml\"\nout = \"" +
                             (dir / "out").string() + "\"\n" + body;
    return parseSweepText(text, dir / "sweep.toml");
}

std::string errorOf(const std::string& body, const fs::path& dir) {
    try {
        parse(body, dir);
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(Overrides, WithoutOverridesTheTextIsTheBaseFile) {
    const SceneSource base = readSceneSource(kBase);
    EXPECT_EQ(applyOverrides(base, {}, "test"), base.text);
}

TEST(Overrides, ReachTheParsedSceneAndLeaveEverythingElseUnchanged) {
    const SceneSource base = readSceneSource(kBase);
    const ScenarioSpec plain = parseScenarioFile(kBase);
    const ScenarioSpec s =
        sceneWithOverrides(base,
                           {{"seed", std::int64_t{7}},
                            {"corrosion.beta2", 25.0},
                            {"clock.kind", std::string("stepped")},
                            {"geometry.size", std::vector<double>{4e-6, 4e-6, 2.5e-6}},
                            {"relax.ratio", 2e-4}},  // a table the base file does not have
                           "test");
    EXPECT_EQ(s.seed, 7u);
    EXPECT_EQ(s.corrosion->beta2, 25.0);
    EXPECT_EQ(s.clock.kind, agedem::corrosion::ClockKind::Stepped);
    EXPECT_EQ(s.geometry.size[2], 2.5e-6);
    EXPECT_EQ(s.relax.ratio, 2e-4);
    // Re-written floats reach the parser bit for bit.
    EXPECT_EQ(s.corrosion->beta1, plain.corrosion->beta1);
    EXPECT_EQ(s.bonds.tensileStrength, plain.bonds.tensileStrength);
    EXPECT_EQ(s.geometry.particleRadius, plain.geometry.particleRadius);
    EXPECT_EQ(s.clock.outputTimes, plain.clock.outputTimes);
    EXPECT_EQ(toText(OverrideValue{25.0}), "25.0");
    EXPECT_EQ(toText(OverrideValue{0.1}), "0.1");
}

TEST(Overrides, RejectedValuesNameTheContextTheFileAndTheKey) {
    const SceneSource base = readSceneSource(kBase);
    try {
        sceneWithOverrides(base, {{"corrosion.beta3", 1.0}}, "SWEEP: variant v");
        FAIL();
    } catch (const ScenarioError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("SWEEP: variant v: "), std::string::npos) << m;
        EXPECT_NE(m.find("sweep-block.toml: corrosion.beta3: unknown key"), std::string::npos) << m;
    }
    EXPECT_THROW(sceneWithOverrides(base, {{"geometry.count", 2.5}}, "t"), ScenarioError);
    EXPECT_THROW(sceneWithOverrides(base, {{"seed.x", std::int64_t{1}}}, "t"), ScenarioError);
    EXPECT_THROW(sceneWithOverrides(base, {{"corrosion..beta2", 1.0}}, "t"), ScenarioError);
}

TEST(Sweep, VariantsAndGridAreParsedInOrderWithTheirOverrides) {
    const fs::path dir = scratch("parse");
    const SweepSpec s = parse(R"(
[[variant]]
name = "a"
set = { seed = 4, corrosion = { beta2 = 22.0 } }
[[variant]]
name = "b"
[grid]
"corrosion.beta2" = [18.0, 24.0]
seed = [1, 2, 3]
)",
                              dir);
    ASSERT_EQ(s.variants.size(), 2u + 6u);
    EXPECT_EQ(s.variants[0].name, "a");
    EXPECT_EQ(s.scenes[0].seed, 4u);
    EXPECT_EQ(s.scenes[0].corrosion->beta2, 22.0);
    EXPECT_EQ(s.scenes[1].seed, 3u);  // the base scene's
    EXPECT_EQ(s.variants[2].name, "grid-000");
    // Cartesian product, the last key (sorted) fastest.
    EXPECT_EQ(s.scenes[2].corrosion->beta2, 18.0);
    EXPECT_EQ(s.scenes[2].seed, 1u);
    EXPECT_EQ(s.scenes[4].seed, 3u);
    EXPECT_EQ(s.scenes[5].corrosion->beta2, 24.0);
    EXPECT_EQ(s.scenes[5].seed, 1u);
    EXPECT_EQ(s.scenes[7].output.dir, dir / "out" / "grid-005");
    EXPECT_EQ(describe(s.variants[2].set), "corrosion.beta2=18.0; seed=1");
    EXPECT_FALSE(fs::exists(dir / "out"));  // parsing writes nothing
}

TEST(Sweep, BadSweepFilesAreOneLineErrorsAndWriteNothing) {
    const fs::path dir = scratch("bad");
    auto expectError = [&](const std::string& body, const std::string& part) {
        const std::string m = errorOf(body, dir);
        EXPECT_NE(m.find(part), std::string::npos) << "got: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    };
    expectError("[[variant]]\nname = \"x\"\nset = { \"corrosion.beta2\" = -1.0 }\n",
                "sweep.toml: variant x: ");
    expectError("[[variant]]\nname = \"x\"\nset = { \"corrosion.beta2\" = -1.0 }\n",
                "corrosion.beta2: must be >= 0");
    expectError("[[variant]]\nname = \"x\"\nset = { \"bonds.strength\" = 1.0 }\n",
                "bonds.strength: unknown key");
    expectError("[[variant]]\nname = \"x\"\n[[variant]]\nname = \"x\"\n", "duplicate name");
    expectError("[[variant]]\nname = \"a/b\"\n", "names a directory");
    expectError("[[variant]]\nname = \"x\"\nset = { \"output.dir\" = \"elsewhere\" }\n",
                "the sweep owns the output directories");
    expectError("[[variant]]\nname = \"x\"\nfoo = 1\n", "variant[0].foo: unknown key");
    expectError("[grid]\nseed = []\n", "grid.seed: must be a non-empty array");
    expectError("[[variant]]\nname = \"x\"\nreference = \"x\"\n",
                "variant[0].reference: \"x\" is the variant itself");
    expectError("[[variant]]\nname = \"x\"\nreference = \"y\"\n",
                "variant[0].reference: no variant is named \"y\"");
    expectError("", "no variants");
    expectError("concurrent = -1\n[[variant]]\nname = \"x\"\n", "concurrent: must be in");
    EXPECT_THROW(parseSweepText("schema_version = 1\nscene = \"missing.toml\"\n[[variant]]\n"
                                "name = \"x\"\n",
                                dir / "sweep.toml"),
                 ScenarioError);
    EXPECT_THROW(parseSweepText("scene = \"sweep-block.toml\"\n", dir / "sweep.toml"),
                 ScenarioError);
    EXPECT_THROW(parseSweepText("schema_version = 1\nscene = \"sweep-block.toml\"\n[[variant\n",
                                dir / "sweep.toml"),
                 ScenarioError);
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Sweep, TheTableIsTheVariantsRunOneByOne) {
    const fs::path dir = scratch("table");
    const SweepSpec s = parse(R"(
[[variant]]
name = "seed3"
[[variant]]
name = "seed4-beta2-24"
set = { seed = 4, "corrosion.beta2" = 24.0 }
)",
                              dir);
    // Two at once, one engine thread each.
    const std::vector<SweepRow> rows = runSweepVariants(s, {0, 1}, 2, 1);
    ASSERT_EQ(rows.size(), 2u);
    for (std::size_t k = 0; k < rows.size(); ++k) {
        SCOPED_TRACE(rows[k].name);
        ASSERT_TRUE(rows[k].completed) << rows[k].message;
        // The same scene parsed by hand and run alone.
        ScenarioSpec alone = parseScenarioFile(kBase);
        if (k == 1) {
            alone.seed = 4;
            alone.corrosion->beta2 = 24.0;
        }
        const RunResult run = runScene(alone);
        EXPECT_EQ(rows[k].stateHash, run.stateHash);
        EXPECT_EQ(rows[k].finalConvergence, run.clock.samples.back().convergence);
        EXPECT_EQ(rows[k].failures, run.failures.size());
        EXPECT_EQ(rows[k].relaxations, run.clock.relaxations);
        // Its outputs in its own directory.
        std::ifstream in(dir / "out" / rows[k].name / "summary.json");
        ASSERT_TRUE(in) << "no summary.json";
        const nlohmann::json j = nlohmann::json::parse(in);
        char hash[32];
        std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(run.stateHash));
        EXPECT_EQ(j["state_hash"].get<std::string>(), hash);
        // A row survives the record used to gather rows over MPI.
        const SweepRow back = decodeRow(encodeRow(rows[k]));
        EXPECT_EQ(sweepTable({back}), sweepTable({rows[k]}));
    }
    EXPECT_NE(rows[0].stateHash, rows[1].stateHash);
    const std::string table = sweepTable({rows[1], rows[0]});  // sorted by index
    EXPECT_EQ(table.rfind("name,overrides,completed,", 0), 0u);
    EXPECT_LT(table.find("\nseed3,"), table.find("\nseed4-beta2-24,"));
    EXPECT_NE(table.find("corrosion.beta2=24.0; seed=4"), std::string::npos);
}

TEST(Sweep, AReferenceDifferenceIsTheLargestGapOverSharedTimesOverTheReferencesEnd) {
    // Hand-made curves: the reference reaches 2 m at its end (t = 20 s); the variant has one
    // sample the reference lacks (t = 30 s, ignored) and t = 0 is not compared.
    const fs::path dir = scratch("reference-oracle");
    const SweepSpec s = parse(R"(
[[variant]]
name = "ref"
[[variant]]
name = "run"
reference = "ref"
)",
                              dir);
    ASSERT_EQ(s.variants[1].reference, "ref");
    std::vector<SweepRow> rows(2);
    rows[0].index = 0;
    rows[0].name = "ref";
    rows[0].completed = true;
    rows[0].samples = {{0.0, 0.0}, {10.0, 1.0}, {20.0, 2.0}};
    rows[1].index = 1;
    rows[1].name = "run";
    rows[1].completed = true;
    rows[1].samples = {{0.0, 0.3}, {10.0, 1.5}, {20.0, 2.2}, {30.0, 3.0}};
    measureAgainstReferences(s, rows);
    EXPECT_TRUE(rows[0].againstReference.reference.empty());
    const ReferenceDifference& d = rows[1].againstReference;
    EXPECT_EQ(d.reference, "ref");
    EXPECT_EQ(d.commonSamples, 2u);
    EXPECT_DOUBLE_EQ(d.largest, 0.25);  // |1.5 - 1| / 2
    EXPECT_EQ(d.largestAt, 10.0);
    EXPECT_NEAR(d.atEnd, 0.1, 1e-15);  // |2.2 - 2| / 2
    // The columns appear, and a row survives the record that gathers rows over MPI.
    const std::string table = sweepTable(rows);
    EXPECT_NE(table.find(",reference,largest_difference,largest_difference_at_s,"),
              std::string::npos)
        << table;
    SweepRow back = decodeRow(encodeRow(rows[1]));
    EXPECT_EQ(back.samples, rows[1].samples);

    // A reference that did not complete gives no figure rather than a wrong one.
    rows[0].completed = false;
    measureAgainstReferences(s, rows);
    EXPECT_EQ(rows[1].againstReference.reference, "ref");
    EXPECT_EQ(rows[1].againstReference.commonSamples, 0u);
    EXPECT_TRUE(std::isnan(rows[1].againstReference.largest));
    // Without references the table keeps its columns.
    EXPECT_EQ(sweepTable({rows[0]}).find("reference"), std::string::npos);
}

TEST(Sweep, AVariantRunAgainstAReferenceOfItselfDiffersByNothingAndALooserClockBySomething) {
    const fs::path dir = scratch("reference-runs");
    const SweepSpec s = parse(R"(
[[variant]]
name = "tight"
set = { "clock.eps" = 0.02 }
[[variant]]
name = "same"
set = { "clock.eps" = 0.02 }
reference = "tight"
[[variant]]
name = "loose"
set = { "clock.eps" = 0.5 }
reference = "tight"
)",
                              dir);
    std::vector<SweepRow> rows = runSweepVariants(s, {0, 1, 2}, 2, 1);
    for (const SweepRow& r : rows) ASSERT_TRUE(r.completed) << r.name << ": " << r.message;
    measureAgainstReferences(s, rows);
    // Deterministic: the same scene is the same curve, sample for sample.
    EXPECT_EQ(rows[1].againstReference.largest, 0.0);
    EXPECT_EQ(rows[1].againstReference.commonSamples, rows[0].samples.size() - 1);  // t > 0
    // The looser clock is measurably off, and by what the two curves say.
    const ReferenceDifference& d = rows[2].againstReference;
    ASSERT_GT(d.commonSamples, 0u);
    // Both clocks sample the scene's output schedule, so the curves align index by index.
    ASSERT_EQ(rows[2].samples.size(), rows[0].samples.size());
    double worst = 0.0;
    for (std::size_t k = 1; k < rows[0].samples.size(); ++k)
        worst = std::max(worst, std::abs(rows[2].samples[k].second - rows[0].samples[k].second));
    EXPECT_DOUBLE_EQ(d.largest, worst / std::abs(rows[0].samples.back().second));
    EXPECT_GT(d.largest, 0.0);
}

TEST(Sweep, RanksShareTheVariantsRoundRobin) {
    EXPECT_EQ(variantsOfRank(5, 0, 2), (std::vector<std::size_t>{0, 2, 4}));
    EXPECT_EQ(variantsOfRank(5, 1, 2), (std::vector<std::size_t>{1, 3}));
    EXPECT_EQ(variantsOfRank(1, 1, 2), std::vector<std::size_t>{});
    EXPECT_EQ(variantsOfRank(3, 0, 1), (std::vector<std::size_t>{0, 1, 2}));
}

TEST(Sweep, AVariantAskedForAgainIsReadAndAKilledOneResumesToTheSameRow) {
    const fs::path dir = scratch("kept");
    SweepSpec s = parse(R"(
checkpoint_interval = 1e-9   # a checkpoint at every clean point
[[variant]]
name = "seed3"
[[variant]]
name = "seed4"
set = { seed = 4 }
)",
                        dir);
    ASSERT_EQ(s.identities.size(), 2u);
    EXPECT_NE(s.identities[0], s.identities[1]);
    EXPECT_EQ(s.checkpointInterval, 1e-9);

    const SweepRow first = runSweepVariant(s, 0, 1);
    ASSERT_TRUE(first.completed) << first.message;
    EXPECT_FALSE(first.kept);
    EXPECT_FALSE(fs::exists(dir / "out" / "seed3" / "checkpoint.bin"));
    const SweepRow again = runSweepVariant(s, 0, 1);
    EXPECT_TRUE(again.kept);
    EXPECT_EQ(sweepTable({again}), sweepTable({first}));  // wall time included: read, not run

    // Variant 1 killed at its second checkpoint, then asked for again: it resumes and ends with
    // the row of the uninterrupted run.
    const RunResult alone = runScene(s.scenes[1]);
    std::size_t written = 0;
    RunHooks kill;
    kill.checkpointWritten = [&](const fs::path&) {
        if (++written == 2) throw std::runtime_error("killed");
    };
    const SweepRow killed = runSweepVariant(s, 1, 1, kill);
    EXPECT_FALSE(killed.completed);
    EXPECT_NE(killed.message.find("killed"), std::string::npos) << killed.message;
    EXPECT_FALSE(fs::exists(dir / "out" / "seed4" / "row.json"));  // an interruption keeps none
    ASSERT_TRUE(fs::exists(dir / "out" / "seed4" / "checkpoint.bin"));
    const SweepRow resumed = runSweepVariant(s, 1, 1);
    ASSERT_TRUE(resumed.completed) << resumed.message;
    EXPECT_FALSE(resumed.kept);
    EXPECT_EQ(resumed.stateHash, alone.stateHash);
    EXPECT_EQ(resumed.finalConvergence, alone.clock.samples.back().convergence);
    EXPECT_EQ(resumed.failures, alone.failures.size());
    EXPECT_FALSE(fs::exists(dir / "out" / "seed4" / "checkpoint.bin"));

    // Another variant under the same name (its overrides changed) is run, not read.
    SweepSpec changed = parse(R"(
[[variant]]
name = "seed3"
set = { "corrosion.beta2" = 24.0 }
)",
                              dir);
    const SweepRow other = runSweepVariant(changed, 0, 1);
    EXPECT_FALSE(other.kept);
    EXPECT_NE(other.stateHash, first.stateHash);
}

TEST(Sweep, OfAGrainTestRunsEachSeedAsTheWholeTestAndGivesTheSpread) {
    const fs::path dir = scratch("grain");
    const fs::path quick = fs::path(AGEDEM_SHIPPED_SCENES_DIR) / "quick" / "components";
    const std::string test =
        "schema_version = 1\nname = \"tq\"\n[components]\nhalfgrain = \"" +
        (quick / "halfgrain.toml").string() + "\"\ncontact = \"" +
        (quick / "contact-B.toml").string() +
        "\"\nconcurrent = false\n[clock]\nend_time = 432000.0\n"
        "[output]\nfirst_time = 60.0\ncount = 4\ntimes = [86400.0, 432000.0]\n";
    std::ofstream(dir / "tq.toml") << test;
    const std::string sweepText = "schema_version = 1\nscene = \"tq.toml\"\nout = \"" +
                                  (dir / "out").string() +
                                  "\"\n[grid]\n\"components.seed\" = [6, 7]\n";
    const SweepSpec s = parseSweepText(sweepText, dir / "sweep.toml");
    ASSERT_TRUE(s.onGrainTests());
    ASSERT_EQ(s.tests.size(), 2u);
    // A bad override of the test is a one-line error naming the variant and the key.
    try {
        parseSweepText(
            "schema_version = 1\nscene = \"tq.toml\"\n[[variant]]\nname = \"v\"\n"
            "set = { \"components.sed\" = 6 }\n",
            dir / "sweep.toml");
        ADD_FAILURE() << "an unknown key of the test was accepted";
    } catch (const ScenarioError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("variant v: "), std::string::npos) << m;
        EXPECT_NE(m.find("components.sed"), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    EXPECT_TRUE(s.scenes.empty());
    EXPECT_EQ(s.times, (std::vector<double>{86400.0, 432000.0}));
    // The seed reaches both components; the output directories are the variants'.
    EXPECT_EQ(s.tests[1].halfGrain.seed, 7u);
    EXPECT_EQ(s.tests[1].contact.seed, 7u);
    EXPECT_EQ(s.tests[1].contact.output.dir, dir / "out" / "grid-001" / "contact");
    // A calibration's own seed override still wins over the test's.
    EXPECT_EQ(grainTestComponent(s.tests[1], GrainComponent::Contact, {{"seed", std::int64_t{3}}},
                                 "t", {})
                  .seed,
              3u);
    EXPECT_EQ(grainTestComponent(s.tests[1], GrainComponent::Contact, {}, "t", {}).seed, 7u);

    const std::vector<SweepRow> rows = runSweepVariants(s, {0, 1}, 1, 1);
    ASSERT_EQ(rows.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
        SCOPED_TRACE(rows[k].name);
        ASSERT_TRUE(rows[k].completed) << rows[k].message;
        // The variant is the test run by hand with its seed: 2 x (half-grain + contact).
        // The test without the sweep, its seeds set by hand.
        GrainTestSpec alone = parseGrainTestText(test, dir / "tq.toml");
        alone.halfGrain.seed = alone.contact.seed = 6 + k;
        alone.outDir = dir / ("alone-" + std::to_string(k));
        alone.halfGrain.output.dir = alone.outDir / "halfgrain";
        alone.contact.output.dir = alone.outDir / "contact";
        const GrainTestResult r = runGrainTest(alone);
        ASSERT_EQ(rows[k].atTimes.size(), 2u);
        for (std::size_t i = 0; i < 2; ++i) {
            double grain = -1.0;
            for (const GrainSample& g : r.samples)
                if (g.time == s.times[i]) grain = g.grain;
            EXPECT_EQ(rows[k].atTimes[i], grain) << i;
        }
        // The counts and the hash are the components' own, as their summaries give them (a
        // row composed from the outputs once read them back as zeros).
        std::size_t failures = 0, relaxations = 0, bonds = 0;
        for (const char* c : {"halfgrain", "contact"}) {
            std::ifstream in(dir / "out" / rows[k].name / c / "summary.json");
            const nlohmann::json sj = nlohmann::json::parse(in);
            failures += sj["failures_total"].get<std::size_t>();
            relaxations += sj["relaxations"].get<std::size_t>();
            bonds += sj["bonds"].get<std::size_t>();
        }
        EXPECT_GT(failures, 0u);
        EXPECT_EQ(rows[k].failures, failures);
        EXPECT_EQ(rows[k].failures, r.halfGrain.failures.size() + r.contact.failures.size());
        EXPECT_EQ(rows[k].relaxations, relaxations);
        EXPECT_GT(rows[k].relaxations, 0u);
        EXPECT_EQ(rows[k].bonds, bonds);
        EXPECT_NE(r.halfGrain.stateHash, 0u);
        EXPECT_NE(r.contact.stateHash, 0u);
        EXPECT_TRUE(fs::exists(dir / "out" / rows[k].name / "convergence.csv"));
        EXPECT_TRUE(fs::exists(dir / "out" / rows[k].name / "contact" / "summary.json"));
    }
    ASSERT_NE(rows[0].atTimes[1], rows[1].atTimes[1]);  // two microstructures
    EXPECT_NE(rows[0].stateHash, rows[1].stateHash);

    // The spread: mean and sample standard deviation of the two seeds at each time.
    const nlohmann::json j = nlohmann::json::parse(sweepSummary(s, rows));
    for (std::size_t i = 0; i < 2; ++i) {
        const double a = rows[0].atTimes[i], b = rows[1].atTimes[i];
        const auto& at = j["at_times"][i];
        EXPECT_EQ(at["count"].get<int>(), 2);
        EXPECT_DOUBLE_EQ(at["mean_m"].get<double>(), 0.5 * (a + b));
        EXPECT_NEAR(at["sd_m"].get<double>(), std::abs(a - b) / std::sqrt(2.0),
                    1e-12 * std::abs(a));
    }
    const std::string table = sweepTable(rows, s.times);
    EXPECT_NE(table.find("state_hash,convergence_at_86400s_m,convergence_at_432000s_m,message"),
              std::string::npos)
        << table;
    // A row survives the MPI record, at-times included.
    EXPECT_EQ(decodeRow(encodeRow(rows[1])).atTimes, rows[1].atTimes);
    // Asked for again: read, not run.
    EXPECT_TRUE(runSweepVariant(s, 0, 1).kept);
}
