// Calibration on grain tests (docs/calibration.md, "Fitting on grain tests"): one parameter of
// the contact disk, tied to its companions, fitted on grain = 2 x (half-grain + contact) against
// curves agedem itself generated for two quick tests; the half-grain runs once for both.
#include "CalibrationFixtures.hpp"

#include <agedem/scene/GrainTest.hpp>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

using namespace agedem::test;

namespace {

const fs::path kQuick = fs::path(AGEDEM_SHIPPED_SCENES_DIR) / "quick";
constexpr double kStrengthTrue = 6e9;  // Pa: the contact bonds' mean tensile and shear strength
constexpr std::uint64_t kSeed = 6;

/// The contact-disk overrides of a strength S: both means S, both spreads S / 5 (the ratio of
/// the shipped disks).
std::vector<Override> strength(double s) {
    return {{"seed", static_cast<std::int64_t>(kSeed)},
            {"bonds.tensile_strength", s},
            {"bonds.shear_strength", s},
            {"bonds.tensile_strength_sd", 0.2 * s},
            {"bonds.shear_strength_sd", 0.2 * s}};
}

/// How a generated test samples its curves: the test's clock and output, and the output
/// samples (by index, the t = 0 equilibrium being 0) that become its measured days.
struct GeneratedSchedule {
    std::string clockAndOutput;
    std::vector<std::size_t> measuredSamples;
};

/// Days 1, 5 and 20 among log-spaced samples from 60 s.
const GeneratedSchedule kPaperDays = {
    "[clock]\nend_time = 1728000.0\n[output]\nfirst_time = 60.0\ncount = 6\n"
    "times = [86400.0, 432000.0, 1728000.0]\n",
    {}};

/// A grain test in dir on the quick half-grain and a contact disk, whose [measured] is agedem's
/// own grain convergence at kStrengthTrue (on days 1, 5, 20 unless `schedule` says otherwise).
/// With `contactConvergence` (m, by sample index) the contact is not run and those values are
/// used instead.
fs::path generatedTest(const fs::path& dir, const std::string& letter, const fs::path& contactFile,
                       const std::vector<Override>& extra = {},
                       const GeneratedSchedule& schedule = kPaperDays,
                       const std::vector<double>* contactConvergence = nullptr) {
    const std::string head = "schema_version = 1\nname = \"t" + letter + "\"\ntest = \"" + letter +
                             "\"\n[components]\nhalfgrain = \"" +
                             (kQuick / "components/halfgrain.toml").string() + "\"\ncontact = \"" +
                             contactFile.string() + "\"\nconcurrent = false\n" +
                             schedule.clockAndOutput;
    const GrainTestSpec test = parseGrainTestText(head, dir / ("t" + letter + ".toml"));
    const RunResult half = runScene(test.halfGrain);
    std::vector<Override> o = strength(kStrengthTrue);
    o.insert(o.end(), extra.begin(), extra.end());
    EXPECT_TRUE(half.clock.completed) << half.clock.message;
    std::vector<double> c;
    if (contactConvergence) {
        c = *contactConvergence;
    } else {
        const RunResult contact =
            runScene(grainTestComponent(test, GrainComponent::Contact, o, "gen", {}));
        EXPECT_TRUE(contact.clock.completed) << contact.clock.message;
        EXPECT_EQ(half.clock.samples.size(), contact.clock.samples.size());
        for (std::size_t k = 0; k < contact.clock.samples.size(); ++k) {
            EXPECT_EQ(contact.clock.samples[k].time, half.clock.samples.at(k).time) << k;
            c.push_back(contact.clock.samples[k].convergence);
        }
    }
    std::vector<std::size_t> picked = schedule.measuredSamples;
    if (picked.empty())
        for (std::size_t k = 0; k < half.clock.samples.size(); ++k)
            for (double day : {1.0, 5.0, 20.0})
                if (half.clock.samples[k].time == day * 86400.0) picked.push_back(k);
    EXPECT_EQ(picked.size(), 3u);
    std::string days = "[measured]\ndays = [", values = "]\nconvergence_nm = [";
    for (std::size_t n = 0; n < picked.size(); ++n) {
        const auto& h = half.clock.samples.at(picked[n]);
        char d[64], v[64];
        std::snprintf(d, sizeof d, "%.17g", h.time / 86400.0);
        std::snprintf(v, sizeof v, "%.17g", 2.0 * (h.convergence + c.at(picked[n])) * 1e9);
        if (n) {
            days += ", ";
            values += ", ";
        }
        days += d;
        values += v;
    }
    const fs::path file = dir / ("t" + letter + ".toml");
    std::ofstream(file) << head << days << values << "]\n";
    return file;
}

/// Copies `from` to `to` (which may be the same file) with the first `find` replaced by
/// `replacement`; `find` must be there.
void copyReplacing(const fs::path& from, const fs::path& to, const std::string& find,
                   const std::string& replacement) {
    std::ifstream in(from);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::size_t at = text.find(find);
    ASSERT_NE(at, std::string::npos) << find << " in " << from;
    text.replace(at, find.size(), replacement);
    std::ofstream(to) << text;
}

/// `dir` (created) with tests B and R of `from`, R edited by copyReplacing.
void testsWithAnEditedR(const fs::path& from, const fs::path& dir, const std::string& find,
                        const std::string& replacement) {
    fs::create_directories(dir);
    fs::copy_file(from / "tB.toml", dir / "tB.toml", fs::copy_options::overwrite_existing);
    copyReplacing(from / "tR.toml", dir / "tR.toml", find, replacement);
}

/// Replaces the completed kept run `identity` by the same run cut at half its clock and marked
/// failed (a runaway), as a disk that crumbles part-way leaves it; returns the failed record.
KeptRun keptCutAsFailed(const KeptRuns& kept, const std::string& identity) {
    const std::optional<KeptRun> whole = kept.find(identity);
    EXPECT_TRUE(whole && whole->completed && !whole->samples.empty());
    KeptRun failed;
    failed.message = "relaxation at t = 1 s: runaway: particle 7 left the model";
    if (whole)
        for (const auto& smp : whole->samples)
            if (smp.time <= 0.5 * whole->samples.back().time) failed.samples.push_back(smp);
    kept.keep(identity, failed);
    return failed;
}

CalibrationSpec onTests(const fs::path& dir, const std::string& extra) {
    const std::string text =
        "schema_version = 1\ntests = [\"tB.toml\", \"tR.toml\"]\ncomponent = \"contact\"\n"
        "seeds = [6]\nstop_factor = 0\n" +
        extra;
    return parseCalibrationText(text, dir / "calibration.toml");
}

const char* kStrengthParameter =
    "[[parameter]]\nkey = \"bonds.tensile_strength\"\nmin = 3e9\nmax = 12e9\nlog = true\n"
    "start = 9e9\n"
    "tied = { \"bonds.shear_strength\" = 1.0, \"bonds.tensile_strength_sd\" = 0.2, "
    "\"bonds.shear_strength_sd\" = 0.2 }\n";

class CalibrationOnTests : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        // One directory per process: ctest runs each test of this suite in its own process,
        // at once.
        s_dir = fs::temp_directory_path() /
                ("agedem-calibration-on-tests-" + std::to_string(::getpid()));
        fs::remove_all(s_dir);
        fs::create_directories(s_dir);
        // Two contacts of different roughness on the quick Test B disk (the quick Test E disk
        // is too slow for the unit suite).
        const fs::path smooth = kQuick / "components/contact-B.toml";
        std::ifstream in(smooth);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const std::string from = "rms = 28.6e-9";
        ASSERT_NE(text.find(from), std::string::npos);
        text.replace(text.find(from), from.size(), "rms = 90e-9");
        std::ofstream(s_dir / "contact-R.toml") << text;
        generatedTest(s_dir, "B", smooth);
        generatedTest(s_dir, "R", s_dir / "contact-R.toml");
    }
    static void TearDownTestSuite() { fs::remove_all(s_dir); }
    static fs::path s_dir;
};
fs::path CalibrationOnTests::s_dir;

}  // namespace

TEST_F(CalibrationOnTests, TiedKeysFollowTheParameterIntoTheFittedComponentOnly) {
    const CalibrationSpec s = onTests(s_dir, kStrengthParameter);
    ASSERT_EQ(s.targets.size(), 2u);
    const ScenarioSpec c = s.trialComponent(1, kSeed, {7e9});
    EXPECT_EQ(c.bonds.tensileStrength, 7e9);
    EXPECT_EQ(c.bonds.shearStrength, 7e9);
    EXPECT_DOUBLE_EQ(c.bonds.tensileStrengthSd, 1.4e9);
    EXPECT_DOUBLE_EQ(c.bonds.shearStrengthSd, 1.4e9);
    // The trial runs at the test's own times; the half-grain keeps its own strengths.
    EXPECT_EQ(c.clock.endTime, 1728000.0);
    EXPECT_EQ(s.fixedComponent(1).bonds.tensileStrength, 750e6);
    // On tests beta1 is no time shift: `set` may give it to the fitted component's trials.
    const CalibrationSpec withBeta1 =
        onTests(s_dir, "set = { \"corrosion.beta1\" = 3e-14 }\n" + std::string(kStrengthParameter));
    EXPECT_EQ(withBeta1.trialComponent(0, kSeed, {7e9}).corrosion->beta1, 3e-14);
    EXPECT_EQ(withBeta1.beta1Reference, 3e-14);  // what the fit reports is what the trials ran
    EXPECT_NE(withBeta1.fixedComponent(0).corrosion->beta1, 3e-14);
}

TEST_F(CalibrationOnTests, SeedOffsetsAddSeedsWithoutChangingTheFirstOnesRuns) {
    // The paper's disks carry seeds of their own (5, 6, 7, ...): `seeds` would give every test
    // the same seed and so other runs than a calibration without it. `seed_offsets` runs each
    // scene at its own seed + the offset, so offset 0 is the calibration without either key,
    // run for run, and a second seed can join a calibration whose first seed's runs exist.
    const fs::path dir = s_dir / "offsets";
    // Test R with a disk seed of its own (21), unlike B's.
    testsWithAnEditedR(s_dir, dir, "concurrent = false\n", "concurrent = false\nseed = 21\n");
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    // onTests() without its `seeds`.
    const auto parse = [&](const std::string& extra) {
        return parseCalibrationText(
            "schema_version = 1\ntests = [\"tB.toml\", \"tR.toml\"]\n"
            "component = \"contact\"\nstop_factor = 0\n" +
                extra + beta1,
            dir / "calibration.toml");
    };
    const CalibrationSpec plain = parse("");
    const CalibrationSpec offsets = parse("seed_offsets = [0, 3]\n");
    ASSERT_EQ(plain.seeds.size(), 1u);
    ASSERT_EQ(offsets.seeds.size(), 2u);
    EXPECT_EQ(offsets.seeds[0], plain.seeds[0]) << "labelled by the first scene's seed";
    EXPECT_EQ(offsets.seeds[1], plain.seeds[0] + 3);
    for (std::size_t k = 0; k < 2; ++k) {
        const std::uint64_t own = plain.trialComponent(k, plain.seeds[0], {}).seed;
        EXPECT_EQ(offsets.trialComponentIdentity(k, offsets.seeds[0], {}),
                  plain.trialComponentIdentity(k, plain.seeds[0], {}))
            << "offset 0 is the same run, test " << k;
        EXPECT_EQ(offsets.trialComponent(k, offsets.seeds[1], {}).seed, own + 3) << k;
        EXPECT_NE(offsets.trialComponentIdentity(k, offsets.seeds[1], {}),
                  plain.trialComponentIdentity(k, plain.seeds[0], {}));
        // The fixed component is shared by every seed, as with `seeds`.
        EXPECT_EQ(offsets.fixedComponentIdentity(k), plain.fixedComponentIdentity(k));
    }
    EXPECT_EQ(plain.trialComponent(1, plain.seeds[0], {}).seed, 21u);
    EXPECT_NE(plain.trialComponent(0, plain.seeds[0], {}).seed, 21u);
    // `seeds` instead gives both tests the seed itself.
    const CalibrationSpec given = parse("seeds = [40]\n");
    EXPECT_EQ(given.trialComponent(0, 40, {}).seed, 40u);
    EXPECT_EQ(given.trialComponent(1, 40, {}).seed, 40u);
    // Bad lists are one-line errors naming the key.
    const auto errorOf = [&](const std::string& extra) {
        try {
            parse(extra);
        } catch (const ScenarioError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    for (const std::string bad :
         {"seed_offsets = [0, 0]\n", "seed_offsets = [-1]\n", "seed_offsets = []\n",
          "seed_offsets = [0]\nseeds = [1]\n", "seed_offsets = [0.5]\n"})
        EXPECT_NE(errorOf(bad).find("seed_offsets"), std::string::npos) << bad << errorOf(bad);
}

TEST_F(CalibrationOnTests, AFixedComponentIsSharedOnlyByTestsThatRunItTheSameWay) {
    // A copy of test B whose [components] seed is its own (12; the half-grain file has 11): the
    // same half-grain file at the same times, but another packing, so another run. Sharing is by
    // the run's identity (the store's name for it), not by the file and its times.
    const fs::path dir = s_dir / "own-seed";
    fs::create_directories(dir);
    std::ifstream in(s_dir / "tB.toml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string at = "concurrent = false\n";
    ASSERT_NE(text.find(at), std::string::npos);
    fs::copy_file(s_dir / "tB.toml", dir / "tB.toml", fs::copy_options::overwrite_existing);
    text.insert(text.find(at) + at.size(), "seed = 12\n");
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"name = \"tB\"", "name = \"tR\""},
          {"test = \"B\"", "test = \"R\""}}) {
        ASSERT_NE(text.find(from), std::string::npos) << from;
        text.replace(text.find(from), from.size(), to);
    }
    std::ofstream(dir / "tR.toml") << text;
    const CalibrationSpec s = onTests(dir, kStrengthParameter);
    EXPECT_EQ(s.fixedComponent(0).file, s.fixedComponent(1).file);
    EXPECT_EQ(s.fixedComponent(0).clock.outputTimes, s.fixedComponent(1).clock.outputTimes);
    EXPECT_NE(s.fixedComponentIdentity(0), s.fixedComponentIdentity(1));
    const FixedCurves fixed = runFixedComponents(s, 1, {});
    ASSERT_EQ(fixed.samples.size(), 2u);
    ASSERT_EQ(fixed.samples[0].size(), fixed.samples[1].size());
    bool differ = false;
    for (std::size_t k = 0; k < fixed.samples[0].size(); ++k)
        differ = differ || fixed.samples[0][k].convergence != fixed.samples[1][k].convergence;
    EXPECT_TRUE(differ) << "the seed-12 half-grain was given test B's curve";
    // The status lists the two runs.
    const CalibrationSpec kept = onTests(
        dir, std::string("out = \"") + (dir / "out").string() + "\"\n" + kStrengthParameter);
    std::size_t fixedRuns = 0;
    for (const CalibrationRunStatus& r : calibrationStatus(kept))
        fixedRuns += r.label.rfind("fixed ", 0) == 0 ? 1 : 0;
    EXPECT_EQ(fixedRuns, 2u);
}

TEST_F(CalibrationOnTests, RecoversTheContactStrengthFromTwoTestsWithOneHalfGrainRun) {
    const CalibrationSpec s =
        onTests(s_dir, std::string(kStrengthParameter) +
                           "[optimizer]\nmethod = \"nelder-mead\"\nmax_evaluations = 8\n"
                           "tolerance = 0.005\n");
    const FixedCurves fixed = runFixedComponents(s, 1, {});
    ASSERT_EQ(fixed.samples.size(), 2u);
    // Both tests use the same half-grain at the same times: one run serves both.
    EXPECT_EQ(fixed.samples[0].size(), fixed.samples[1].size());
    const SeedFit f = fitSeed(s, kSeed, 1, fixed);
    ASSERT_EQ(f.targets.size(), 2u);
    std::printf(
        "contact strength: %.4g Pa (true %.4g) after %zu runs, objective %.3g "
        "(start %.3g), B %.3g, R %.3g\n",
        f.values.at(0), kStrengthTrue, f.evaluations.size(), f.objective,
        f.evaluations.front().objective, f.targets[0].objective, f.targets[1].objective);
    // The curves are agedem's own at kStrengthTrue, so the objective there is 0; failures make
    // the objective a step function of the strength, so the fit lands on the step that holds
    // the truth: within a few percent.
    EXPECT_LT(f.objective, 0.1 * f.evaluations.front().objective);
    EXPECT_NEAR(std::log(f.values.at(0) / kStrengthTrue), 0.0, 0.05);
    // The RMS of the two tests' objectives.
    EXPECT_NEAR(f.objective,
                std::sqrt(0.5 * (f.targets[0].objective * f.targets[0].objective +
                                 f.targets[1].objective * f.targets[1].objective)),
                1e-12);
    // The grain curve of each test is 2 x (half-grain + contact) of the best runs: residuals at
    // the three measured days.
    EXPECT_EQ(f.targets[1].residuals.size(), 3u);
    const SeedFit back = decodeSeedFit(encodeSeedFit(f));
    ASSERT_EQ(back.targets.size(), 2u);
    EXPECT_EQ(back.targets[1].name, "R");
    EXPECT_EQ(back.targets[1].fitted.convergence, f.targets[1].fitted.convergence);
}

TEST_F(CalibrationOnTests, BadFilesAreOneLineErrors) {
    auto errorOf = [&](const std::string& text) -> std::string {
        try {
            parseCalibrationText(text, s_dir / "calibration.toml");
        } catch (const ScenarioError& e) {
            return e.what();
        }
        return "(no error)";
    };
    auto expectError = [&](const std::string& text, const std::string& part) {
        const std::string m = errorOf(text);
        EXPECT_NE(m.find(part), std::string::npos) << "got: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    };
    const std::string head = "schema_version = 1\ntests = [\"tB.toml\"]\n";
    expectError(head + "scene = \"tB.toml\"\n" + kStrengthParameter, "tests: give either scene");
    expectError(head + "component = \"platen\"\n" + kStrengthParameter,
                "component: must be one of");
    expectError(head + "[measured]\ntime_s = [1.0]\nconvergence_m = [1e-9]\n" + kStrengthParameter,
                "measured: the grain tests carry their own");
    expectError("schema_version = 1\ntests = [\"tB.toml\", \"tB.toml\"]\n" +
                    std::string(kStrengthParameter),
                "tests: duplicate test B");
    expectError(head +
                    "[[parameter]]\nkey = \"bonds.tensile_strength\"\nmin = 3e9\nmax = 12e9\n"
                    "tied = { \"bonds.shear_strength\" = \"x\" }\n",
                "parameter[0].tied.bonds.shear_strength: must be a number");
    expectError(head +
                    "[[parameter]]\nkey = \"bonds.tensile_strength\"\nmin = 3e9\nmax = 12e9\n"
                    "tied = { \"bonds.tensile_strength\" = 1.0 }\n",
                "is already fitted or tied");
    expectError(head +
                    "[[parameter]]\nkey = \"bonds.tensile_strength\"\nmin = 3e9\nmax = 12e9\n"
                    "tied = { \"bonds.shear_strenght\" = 1.0 }\n",
                "bonds.shear_strenght: unknown key");
    // A test without measured data has nothing to score.
    std::ofstream(s_dir / "unmeasured.toml")
        << "schema_version = 1\n[components]\nhalfgrain = \""
        << (kQuick / "components/halfgrain.toml").string() << "\"\ncontact = \""
        << (kQuick / "components/contact-B.toml").string() << "\"\n";
    expectError(
        "schema_version = 1\ntests = [\"unmeasured.toml\"]\n" + std::string(kStrengthParameter),
        "has no [measured] table");
}

TEST_F(CalibrationOnTests, AGridPlansItsRunsOnceAndTheFitReadsThemFromTheKeptRuns) {
    const std::string grid =
        std::string(kStrengthParameter) + "values = [5e9, 7e9]\n[optimizer]\nmethod = \"grid\"\n";
    const CalibrationSpec s = onTests(s_dir, grid);
    // Test by test in the file's order, then grid point by grid point.
    const std::vector<PlannedRun> planned = plannedRuns(s);
    ASSERT_EQ(planned.size(), 4u);
    EXPECT_EQ(planned[0].label, "test B, seed 6, bonds.tensile_strength = 5000000000");
    EXPECT_EQ(planned[3].label, "test R, seed 6, bonds.tensile_strength = 7000000000");
    EXPECT_EQ(planned[1].scene.bonds.tensileStrength, 7e9);
    EXPECT_DOUBLE_EQ(planned[1].scene.bonds.shearStrengthSd, 1.4e9);
    EXPECT_EQ(planned[2].identity, s.trialComponentIdentity(1, kSeed, {5e9}));
    // The identity's layout is what names kept runs: version and format first, the scene text,
    // then the test's settings (a change here orphans every kept run of earlier builds).
    EXPECT_EQ(planned[0].identity.rfind("agedem ", 0), 0u);
    EXPECT_NE(
        planned[0].identity.find(", kept-run format " + std::to_string(kKeptRunFormat) + "\n"),
        std::string::npos);
    EXPECT_NE(planned[0].identity.find("\n# grain-test settings\nend_time = 1728000\n"),
              std::string::npos)
        << planned[0].identity;
    // Identities differ between points and tests, and a `set` override changes them too.
    EXPECT_NE(planned[0].identity, planned[1].identity);
    EXPECT_NE(planned[0].identity, planned[2].identity);
    EXPECT_NE(onTests(s_dir, "set = { \"clock.eps\" = 0.2 }\n" + grid)
                  .trialComponentIdentity(0, kSeed, {5e9}),
              planned[0].identity);
    EXPECT_NE(s.fixedComponentIdentity(0), planned[0].identity);
    EXPECT_TRUE(plannedRuns(onTests(s_dir, kStrengthParameter)).empty());  // an optimiser
    // The store: OUT/runs, or a `runs` directory another calibration may share.
    EXPECT_EQ(s.keptRuns().runDir("x").parent_path(), s.outDir / "runs");
    EXPECT_EQ(onTests(s_dir, "runs = \"shared/kept\"\n" + grid).keptRuns().runDir("x"),
              fs::path("shared/kept") / s.keptRuns().runDir("x").filename());

    const FixedCurves fixed = runFixedComponents(s, 1, {});
    const SeedFit fresh = fitSeed(s, kSeed, 1, fixed);
    ASSERT_EQ(fresh.evaluations.size(), 2u);

    const KeptRuns kept(s_dir / "kept-grid");
    for (const PlannedRun& p : planned) ASSERT_TRUE(kept.run(p.scene, p.identity).completed);
    const SeedFit fromKept = fitSeed(s, kSeed, 1, fixed, kept);
    EXPECT_EQ(fromKept.values, fresh.values);
    EXPECT_EQ(fromKept.objective, fresh.objective);
    for (std::size_t k = 0; k < 2; ++k)
        EXPECT_EQ(fromKept.evaluations[k].objective, fresh.evaluations[k].objective) << k;

    // The fit reads the kept runs instead of running: a doctored record moves its objective.
    auto [identity, run] =
        decodeKeptRun(encodeKeptRun(planned[1].identity, *kept.find(planned[1].identity)));
    for (auto& smp : run.samples) smp.convergence *= 3.0;
    kept.keep(identity, run);
    const SeedFit doctored = fitSeed(s, kSeed, 1, fixed, kept);
    EXPECT_EQ(doctored.evaluations[0].objective, fresh.evaluations[0].objective);
    EXPECT_NE(doctored.evaluations[1].objective, fresh.evaluations[1].objective);
}

TEST_F(CalibrationOnTests, TheContactsBeta1IsFittedByTheTimeShiftOfOneRunPerTest) {
    // "Measured" curves whose contact part is the disk's beta1 at 1e-14 m/s, a fifth of the
    // fit's reference 5e-14: by the time-scale identity that is the reference run on a time
    // axis multiplied by 5, which is how they are made here (the fit's own reference run of
    // each disk, read at 5 t), so that the fit must return 1e-14 to round-off and any error of
    // the time shift shows. The identity itself is TimeScaleTest's. Run instead at 1e-14, the
    // disk differs from that reading by the equilibrium noise of two runs (about 0.5 % of its
    // curve, as much as a change of beta1 by 1e-9 makes), which this flat objective (the quick
    // half-grain carries most of the grain convergence) turns into up to ~15 % of beta1
    // (docs/calibration.md, "Fitting on grain tests").
    // With bounds [2e-15, 5e-14] m/s, reference 5e-14 and measured days 1 to 5, the fit run
    // samples 22 times log-spaced from 0.04 to 5 days (10 per decade), 0.04 x 5^(k/7) days; the
    // half-grain of the generated tests samples 0.2 x 5^(k/7) days (k = 0..14, the fit run's
    // first 15 times 5), and the measured days 1, 5^(4/7) and 5 are its samples 7, 11, 14.
    constexpr double kBeta1True = 1e-14;  // m/s
    constexpr double kScale = 5e-14 / kBeta1True;
    const fs::path dir = s_dir / "beta1";
    fs::create_directories(dir);
    const std::vector<Override> beta1 = {{"corrosion.beta1", kBeta1True}};
    const GeneratedSchedule scaled = {
        "[clock]\nend_time = 432000.0\n[output]\nfirst_time = 17280.0\ncount = 15\ntimes = []\n",
        {8, 12, 15}};
    const std::string settings =
        "set = { \"bonds.tensile_strength\" = 6e9, \"bonds.shear_strength\" = 6e9, "
        "\"bonds.tensile_strength_sd\" = 1.2e9, \"bonds.shear_strength_sd\" = 1.2e9 }\n"
        "[beta1]\nmin = 2e-15\nmax = 5e-14\nreference = 5e-14\n";
    // First the files with the half-grain alone (to plan the fit's runs), then the contacts
    // from the fit's own reference runs.
    const std::vector<double> none(16, 0.0);
    const std::array<std::pair<const char*, fs::path>, 2> disks = {
        std::pair<const char*, fs::path>{"B", kQuick / "components/contact-B.toml"},
        std::pair<const char*, fs::path>{"R", s_dir / "contact-R.toml"}};
    for (const auto& [letter, file] : disks) generatedTest(dir, letter, file, beta1, scaled, &none);
    {
        const CalibrationSpec planning = onTests(dir, settings);
        for (std::size_t t = 0; t < disks.size(); ++t) {
            const RunResult ref = runScene(planning.trialComponent(t, kSeed, {}));
            ASSERT_TRUE(ref.clock.completed) << ref.clock.message;
            ASSERT_GE(ref.clock.samples.size(), 16u);
            std::vector<double> contact;
            for (std::size_t k = 0; k < 16; ++k)
                contact.push_back(ref.clock.samples[k].convergence);
            generatedTest(dir, disks[t].first, disks[t].second, beta1, scaled, &contact);
        }
    }
    const CalibrationSpec s = onTests(dir, settings);
    ASSERT_TRUE(s.beta1Fitted);
    // Beta1 only: one trial, planned up front as a grid's (one run per test).
    ASSERT_EQ(plannedRuns(s).size(), 2u);
    EXPECT_EQ(plannedRuns(s)[1].label, "test R, seed 6");
    // The trial runs at the reference over the whole shift range, on log-spaced samples.
    const ScenarioSpec trial = s.trialComponent(1, kSeed, {});
    EXPECT_EQ(trial.corrosion->beta1, 5e-14);
    EXPECT_DOUBLE_EQ(trial.clock.endTime, 432000.0);
    EXPECT_NEAR(trial.output.firstTime, 86400.0 * 2e-15 / 5e-14, 1e-12 * 86400.0);
    EXPECT_TRUE(trial.output.times.empty());
    // The alignment the generated tests rely on (see the top of this test).
    ASSERT_EQ(trial.clock.outputTimes.size(), 22u);
    for (std::size_t k = 0; k < 15; ++k)
        EXPECT_NEAR(trial.clock.outputTimes[k] * kScale,
                    17280.0 * std::pow(25.0, static_cast<double>(k) / 14.0), 1e-12 * 432000.0)
            << "output " << k;
    // ... and only the fitted component: the half-grain keeps its own beta1.
    EXPECT_NE(s.fixedComponent(1).corrosion->beta1, 5e-14);
    EXPECT_NE(s.trialComponentIdentity(1, kSeed, {}),
              onTests(dir, "[beta1]\nmin = 2e-15\nmax = 5e-14\nreference = 2e-14\n")
                  .trialComponentIdentity(1, kSeed, {}));

    const FixedCurves fixed = runFixedComponents(s, 1, {});
    const SeedFit f = fitSeed(s, kSeed, 1, fixed);
    std::printf("contact beta1: %.10g m/s (true %.4g) from %zu run(s) per test, objective %.3g\n",
                f.beta1, kBeta1True, f.evaluations.size(), f.objective);
    // One trial: beta1 costs no runs. The measured contact is the trial run itself on the
    // scaled axis, so the fit returns beta1 to round-off (1e-6 and an objective of 1e-9 leave
    // orders of magnitude of room above it); an output schedule
    // that is not the scaled copy, or a time shift applied the wrong way, moves it by far more.
    constexpr double kBeta1LogBound = 1e-6, kObjectiveBound = 1e-9;
    ASSERT_EQ(f.evaluations.size(), 1u);
    EXPECT_NEAR(std::log(f.beta1 / kBeta1True), 0.0, kBeta1LogBound);
    EXPECT_LT(f.objective, kObjectiveBound);
    ASSERT_EQ(f.targets.size(), 2u);
    // The fitted grain curve is on the data's time axis: it passes the measured days.
    EXPECT_GT(f.targets[1].fitted.time.back(), 20.0 * 86400.0 * 0.99);

    // set.corrosion.beta1 and a [beta1] table contradict each other.
    try {
        onTests(dir, "set = { \"corrosion.beta1\" = 1e-14 }\n[beta1]\nmin = 2e-15\nmax = 5e-14\n");
        ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("set.corrosion.beta1: is fitted by the [beta1] table"),
                  std::string::npos)
            << e.what();
    }
}

namespace {

/// A copy of generated test `letter` in dir, renamed `as`, without its [measured] table (a test
/// to predict): the same components, clock and output times, so its fitted component's run is
/// the original's.
fs::path unmeasuredCopy(const fs::path& dir, const std::string& letter, const std::string& as) {
    std::ifstream in(dir / ("t" + letter + ".toml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text = text.substr(0, text.find("[measured]"));
    const auto rename = [&](const std::string& from, const std::string& to) {
        const std::size_t at = text.find(from);
        if (at != std::string::npos) text.replace(at, from.size(), to);
    };
    rename("name = \"t" + letter + "\"", "name = \"t" + as + "\"");
    rename("test = \"" + letter + "\"", "test = \"" + as + "\"");
    const fs::path file = dir / ("t" + as + ".toml");
    std::ofstream(file) << text;
    return file;
}

}  // namespace

TEST_F(CalibrationOnTests, APredictedTestIsReadAtTheFittedBeta1FromItsRunAtTheReference) {
    // Test P is test R without its measurement: the same components at the same output times,
    // so its fitted component's run at the reference is R's (the same identity), and its
    // prediction at the fitted beta1 must be R's fitted model at those times, to round-off.
    const fs::path dir = s_dir / "predict";
    fs::create_directories(dir);
    unmeasuredCopy(s_dir, "R", "P");
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    const std::string runs = "runs = \"" + (dir / "runs").string() + "\"\n";
    const CalibrationSpec s = onTests(s_dir, "predict = [\"tP.toml\"]\n" + runs + beta1);
    ASSERT_EQ(s.predictions.size(), 1u);
    EXPECT_EQ(s.predictions[0].name, "P");
    ASSERT_EQ(s.predictions[0].measured.time.size(), 3u);  // its output times: days 1, 5, 20
    EXPECT_EQ(s.predictions[0].measured.time.back(), 20.0 * 86400.0);
    EXPECT_TRUE(s.predictions[0].measured.convergence.empty());
    // Planned after the fitted tests; the same run as R's, by identity.
    const std::vector<PlannedRun> planned = plannedRuns(s);
    ASSERT_EQ(planned.size(), 3u);
    EXPECT_EQ(planned[2].label, "prediction P, seed 6");
    EXPECT_EQ(planned[2].identity, planned[1].identity);
    EXPECT_EQ(planned[2].scene.clock.stopConvergence, 0.0) << "nothing measured to stop at";

    const KeptRuns kept = s.keptRuns();
    for (const PlannedRun& p : planned) ASSERT_TRUE(kept.run(p.scene, p.identity).completed);
    const FixedCurves fixed = runFixedComponents(s, 1, {}, kept);
    ASSERT_EQ(fixed.samples.size(), 3u);
    const SeedFit f = fitSeed(s, kSeed, 1, fixed, kept);
    ASSERT_TRUE(std::isfinite(f.beta1));
    ASSERT_EQ(f.predictions.size(), 1u);
    const TargetPrediction& p = f.predictions[0];
    ASSERT_TRUE(p.completed) << p.message;
    ASSERT_EQ(p.grain.size(), 3u);
    const Curve& r = s.targets[1].measured;
    ASSERT_EQ(f.targets[1].residuals.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(p.time[i], r.time[i]);
        EXPECT_NEAR(p.grain[i], r.convergence[i] + f.targets[1].residuals[i],
                    1e-12 * std::abs(r.convergence[i]))
            << "day " << p.time[i] / 86400.0;
        EXPECT_GT(p.grain[i], 0.0);
    }
    // One seed: the mean is the seed's prediction, the spread 0; through the record that MPI
    // ranks send, unchanged.
    const SeedFit sent = decodeSeedFit(encodeSeedFit(f));
    ASSERT_EQ(sent.predictions.size(), 1u);
    EXPECT_EQ(sent.predictions[0].grain, p.grain);
    const CalibrationResult result = summarizeCalibration(s, {sent});
    ASSERT_EQ(result.predictionMean.size(), 1u);
    EXPECT_EQ(result.predictionMean[0], p.grain);
    EXPECT_EQ(result.predictionSpread[0], std::vector<double>(3, 0.0));
    // Part-way (here: every run complete) --status reads the same values at the joint best.
    const std::vector<ProvisionalFit> pf = provisionalFits(s, 0.5 * f.beta1);
    ASSERT_EQ(pf.size(), 1u);
    ASSERT_TRUE(pf[0].joint);
    EXPECT_EQ(pf[0].joint->beta1, f.beta1);
    ASSERT_EQ(pf[0].predictions.size(), 1u);
    for (std::size_t i = 0; i < 3; ++i) {
        const ProvisionalPoint& pt = pf[0].predictions[0].points.at(i);
        EXPECT_EQ(pt.coveredBeta1, s.beta1Max);
        ASSERT_TRUE(pt.modelAtJoint);
        EXPECT_EQ(*pt.modelAtJoint, p.grain[i]);
        ASSERT_TRUE(pt.modelAtAsked);
        EXPECT_LE(*pt.modelAtAsked, *pt.modelAtJoint) << "creep: a slower beta1 converges less";
    }

    // On a grid the prediction is read at the seed's best point, from that point's run: P is R
    // unmeasured, so it is R's fitted model there.
    const std::string grid =
        std::string(kStrengthParameter) + "values = [5e9, 7e9]\n[optimizer]\nmethod = \"grid\"\n";
    const CalibrationSpec g = onTests(s_dir, "predict = [\"tP.toml\"]\n" + runs + beta1 + grid);
    const std::vector<PlannedRun> gridRuns = plannedRuns(g);
    ASSERT_EQ(gridRuns.size(), 6u);  // B, R and P at each of the two points
    for (const PlannedRun& point : gridRuns)
        ASSERT_TRUE(kept.run(point.scene, point.identity).completed);
    const SeedFit gf = fitSeed(g, kSeed, 1, runFixedComponents(g, 1, {}, kept), kept);
    ASSERT_EQ(gf.values.size(), 1u);
    ASSERT_EQ(gf.predictions.size(), 1u);
    ASSERT_TRUE(gf.predictions[0].completed) << gf.predictions[0].message;
    ASSERT_EQ(gf.predictions[0].grain.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i)
        EXPECT_NEAR(gf.predictions[0].grain[i], r.convergence[i] + gf.targets[1].residuals[i],
                    1e-12 * std::abs(r.convergence[i]))
            << "day " << r.time[i] / 86400.0;

    // A prediction needs beta1 by the time shift on planned runs, a name of its own and times
    // to be read at.
    const auto errorOf = [&](const std::string& extra) {
        try {
            onTests(s_dir, extra);
        } catch (const ScenarioError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(errorOf("predict = [\"tP.toml\"]\n" + beta1 + kStrengthParameter)
                  .find("predict: needs a calibration that fits beta1 by the time shift"),
              std::string::npos)
        << "an optimiser's fit would need a prediction run of its own";
    EXPECT_NE(errorOf("predict = [\"tR.toml\"]\n" + beta1)
                  .find("predict: test R is already fitted or predicted"),
              std::string::npos);
    {
        std::ifstream in(s_dir / "tP.toml");
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const std::string from = "times = [";
        ASSERT_NE(text.find(from), std::string::npos);
        text = text.substr(0, text.find(from)) + "times = []\n";
        std::ofstream(s_dir / "tQ.toml") << text;
    }
    EXPECT_NE(errorOf("predict = [\"tQ.toml\"]\n" + beta1).find("has no output times > 0 s"),
              std::string::npos)
        << errorOf("predict = [\"tQ.toml\"]\n" + beta1);
}

TEST_F(CalibrationOnTests, APredictionWhoseRunFailedIsReadUpToWhereItReached) {
    // A predicted disk that loses its equilibrium part-way (a crumbling frictionless disk ends
    // in a runaway) still holds equilibria up to its failure: at the fitted beta1 the days its
    // run reached are predicted, the later ones are not, and the fit is untouched. Test F is
    // test R without its measurement, on a copy of R's disk under another description, so it
    // is a run of its own; its record in the store is R's run cut short and marked failed.
    const fs::path dir = s_dir / "predict-failed";
    fs::create_directories(dir);
    copyReplacing(s_dir / "contact-R.toml", s_dir / "contact-F.toml", "description = \"",
                  "description = \"crumbling copy of ");
    const fs::path testF = unmeasuredCopy(s_dir, "R", "F");
    copyReplacing(testF, testF, (s_dir / "contact-R.toml").string(),
                  (s_dir / "contact-F.toml").string());
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    const std::string runs = "runs = \"" + (dir / "runs").string() + "\"\n";
    const CalibrationSpec fitOnly = onTests(s_dir, runs + beta1);
    const CalibrationSpec s = onTests(s_dir, "predict = [\"tF.toml\"]\n" + runs + beta1);
    const std::vector<PlannedRun> planned = plannedRuns(s);
    ASSERT_EQ(planned.size(), 3u);
    ASSERT_NE(planned[2].identity, planned[1].identity) << "F must be a run of its own";
    const KeptRuns kept = s.keptRuns();
    for (std::size_t k = 0; k < 2; ++k)
        ASSERT_TRUE(kept.run(planned[k].scene, planned[k].identity).completed);
    const FixedCurves fixed = runFixedComponents(s, 1, {}, kept);
    const SeedFit fit = fitSeed(fitOnly, kSeed, 1, runFixedComponents(fitOnly, 1, {}, kept), kept);
    ASSERT_TRUE(std::isfinite(fit.beta1));
    const double timeScale = fit.beta1 / s.beta1Reference;

    // F's record: R's samples up to the first one at or past day 5 at the fitted beta1.
    const std::optional<KeptRun> r0 = kept.find(planned[1].identity);
    ASSERT_TRUE(r0);
    const std::vector<agedem::corrosion::ConvergenceSample>& whole = r0->samples;
    std::size_t cut = 0;
    while (cut + 1 < whole.size() && whole[cut].time < 5.0 * 86400.0 * timeScale) ++cut;
    KeptRun failed;
    failed.completed = false;
    failed.message = "relaxation at t = 1 s: runaway: particle 7 left the model";
    failed.samples.assign(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut) + 1);
    ASSERT_GE(failed.samples.back().time, 5.0 * 86400.0 * timeScale);
    ASSERT_LT(failed.samples.back().time, 20.0 * 86400.0 * timeScale)
        << "the cut must leave day 20 out of reach at the fitted beta1";
    kept.keep(planned[2].identity, failed);

    const SeedFit f = fitSeed(s, kSeed, 1, fixed, kept);
    EXPECT_EQ(f.beta1, fit.beta1) << "a prediction does not move the fit";
    ASSERT_EQ(f.predictions.size(), 1u);
    const TargetPrediction& p = f.predictions[0];
    EXPECT_FALSE(p.completed);
    EXPECT_EQ(p.message, failed.message);
    ASSERT_EQ(p.grain.size(), 2u) << "days 1 and 5 reached, day 20 not";
    const Curve& r = s.targets[1].measured;
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(p.time[i], r.time[i]);
        EXPECT_NEAR(p.grain[i], r.convergence[i] + f.targets[1].residuals.at(i),
                    1e-12 * std::abs(r.convergence[i]))
            << "day " << p.time[i] / 86400.0 << ": R's fitted model, read from the cut run";
    }
    // Through the MPI record and the summary: the unreached day has no mean.
    const CalibrationResult result = summarizeCalibration(s, {decodeSeedFit(encodeSeedFit(f))});
    ASSERT_EQ(result.predictionMean.at(0).size(), 3u);
    EXPECT_EQ(result.predictionMean[0][0], p.grain[0]);
    EXPECT_EQ(result.predictionMean[0][1], p.grain[1]);
    EXPECT_TRUE(std::isnan(result.predictionMean[0][2]));
    // Part-way, --status reads the failed run the same way and says why it ended.
    const std::vector<ProvisionalFit> pf = provisionalFits(s, std::nullopt);
    ASSERT_EQ(pf.size(), 1u);
    ASSERT_TRUE(pf[0].joint);
    EXPECT_EQ(pf[0].joint->beta1, f.beta1);
    ASSERT_EQ(pf[0].predictions.size(), 1u);
    const ProvisionalTarget& t = pf[0].predictions[0];
    EXPECT_EQ(t.endedBecause, failed.message);
    EXPECT_EQ(t.reachedTime, failed.samples.back().time);
    ASSERT_EQ(t.points.size(), 3u);
    for (std::size_t i = 0; i < 2; ++i) {
        ASSERT_TRUE(t.points[i].modelAtJoint) << i;
        EXPECT_EQ(*t.points[i].modelAtJoint, p.grain[i]);
    }
    EXPECT_FALSE(t.points[2].modelAtJoint);
    EXPECT_DOUBLE_EQ(t.points[2].coveredBeta1,
                     s.beta1Reference * failed.samples.back().time / (20.0 * 86400.0));
}

TEST_F(CalibrationOnTests, AFittedTestWhoseRunFailedIsScoredUpToWhereItReached) {
    // The paper-scale frictionless disks crumble and collapse at 6 to 9 days of the reference
    // clock: their runs end in a runaway. Up to there their samples are equilibria, and by the
    // time shift a beta1 b needs the run only up to t b / beta1_ref, so the fit scores every
    // beta1 up to the one at which the run still reaches the last measured day; above it the
    // model has no equilibrium at that day. Test R's run here is cut at half its clock and
    // marked failed: the fit is bounded there, and --status and the fit agree.
    const fs::path dir = s_dir / "fitted-failed";
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    const std::string runs = "runs = \"" + (dir / "runs").string() + "\"\n";
    const CalibrationSpec s = onTests(s_dir, runs + beta1);
    const std::vector<PlannedRun> planned = plannedRuns(s);
    ASSERT_EQ(planned.size(), 2u);
    const KeptRuns kept = s.keptRuns();
    for (const PlannedRun& p : planned) ASSERT_TRUE(kept.run(p.scene, p.identity).completed);
    const FixedCurves fixed = runFixedComponents(s, 1, {}, kept);
    const SeedFit whole = fitSeed(s, kSeed, 1, fixed, kept);
    ASSERT_TRUE(std::isfinite(whole.beta1));

    KeptRun failed = keptCutAsFailed(kept, planned[1].identity);
    const double lastMeasured = s.targets[1].measured.time.back();
    const double reach = s.beta1Reference * failed.samples.back().time / lastMeasured;
    ASSERT_GT(reach, s.beta1Min);
    ASSERT_LT(reach, whole.beta1) << "the cut must bound the fit";

    const SeedFit f = fitSeed(s, kSeed, 1, fixed, kept);
    ASSERT_EQ(f.evaluations.size(), 1u);
    EXPECT_TRUE(f.evaluations[0].completed) << f.evaluations[0].message;
    EXPECT_LE(f.beta1, reach * (1.0 + 1e-12));
    EXPECT_GT(f.beta1, 0.9 * reach) << "the unbounded best lies above: the bound holds it";
    EXPECT_NE(f.evaluations[0].message.find("runaway"), std::string::npos);
    EXPECT_NE(f.evaluations[0].message.find("(the best lies there)"), std::string::npos)
        << f.evaluations[0].message;
    // Every residual is within the run: the fitted beta1 maps day 20 onto its samples.
    ASSERT_EQ(f.targets.size(), 2u);
    for (double r : f.targets[1].residuals) EXPECT_TRUE(std::isfinite(r));
    // --status: the same bound and best, flagged as a failure's.
    const std::vector<ProvisionalFit> pf = provisionalFits(s, std::nullopt);
    ASSERT_EQ(pf.size(), 1u);
    EXPECT_TRUE(pf[0].unavailable.empty()) << pf[0].unavailable;
    ASSERT_TRUE(pf[0].joint);
    EXPECT_DOUBLE_EQ(pf[0].coveredBeta1, reach);
    EXPECT_TRUE(pf[0].coverageEndedByFailure);
    EXPECT_TRUE(pf[0].jointAtCoverageEdge);
    EXPECT_DOUBLE_EQ(pf[0].joint->beta1, f.beta1);
    EXPECT_EQ(pf[0].targets[1].endedBecause, failed.message);
    // A failed run with no sample at all still leaves nothing to score.
    failed.samples.clear();
    kept.keep(planned[1].identity, failed);
    EXPECT_FALSE(std::isfinite(fitSeed(s, kSeed, 1, fixed, kept).beta1));
    EXPECT_FALSE(provisionalFits(s, std::nullopt)[0].unavailable.empty());
}

TEST_F(CalibrationOnTests, AGridWithTheTimeShiftScoresEachPointPartWayLikeABeta1OnlyFit) {
    // The step-2 question with friction: beta1 by the time shift at each point of a grid of a
    // second parameter. A reference run at the top of a wide beta1 range can crumble before its
    // last measured day, as the beta1-only runs do; it bounds that point's beta1 instead of
    // failing the point, and --status reads every point part-way as it does one.
    const fs::path dir = s_dir / "grid-failed";
    const std::string runs = "runs = \"" + (dir / "runs").string() + "\"\n";
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    const std::string grid =
        std::string(kStrengthParameter) + "values = [5e9, 7e9]\n[optimizer]\nmethod = \"grid\"\n";
    const CalibrationSpec s = onTests(s_dir, runs + beta1 + grid);
    ASSERT_TRUE(s.readsRunsPartWay());
    ASSERT_FALSE(onTests(s_dir, runs + beta1 + kStrengthParameter).readsRunsPartWay())
        << "an optimiser's trials are not planned";
    const std::vector<PlannedRun> planned = plannedRuns(s);
    ASSERT_EQ(planned.size(), 4u);  // B at 5, 7 GPa, then R at 5, 7 GPa
    // A beta1-only file that sets the chosen point's values (to add predictions there) names
    // the same runs: it shares them instead of running them again.
    // (TOML floats, as the grid's values are: an integer literal would be another scene text.)
    const std::string set =
        "set = { \"bonds.tensile_strength\" = 7e9, \"bonds.shear_strength\" = 7e9, "
        "\"bonds.tensile_strength_sd\" = 1.4e9, \"bonds.shear_strength_sd\" = 1.4e9 }\n";
    const CalibrationSpec atPoint = onTests(s_dir, runs + set + beta1);
    ASSERT_TRUE(atPoint.parameters.empty());
    EXPECT_EQ(atPoint.trialComponentIdentity(0, kSeed, {}), planned[1].identity);
    EXPECT_EQ(atPoint.trialComponentIdentity(1, kSeed, {}), planned[3].identity);
    const KeptRuns kept = s.keptRuns();
    for (const PlannedRun& p : planned) ASSERT_TRUE(kept.run(p.scene, p.identity).completed);
    const FixedCurves fixed = runFixedComponents(s, 1, {}, kept);
    const SeedFit whole = fitSeed(s, kSeed, 1, fixed, kept);
    ASSERT_EQ(whole.evaluations.size(), 2u);

    // Test R's run at 7 GPa crumbles at half its clock.
    const KeptRun failed = keptCutAsFailed(kept, planned[3].identity);
    const double reach =
        s.beta1Reference * failed.samples.back().time / s.targets[1].measured.time.back();
    ASSERT_GT(reach, s.beta1Min);

    const SeedFit f = fitSeed(s, kSeed, 1, fixed, kept);
    ASSERT_EQ(f.evaluations.size(), 2u);
    // The point whose runs completed is scored as before; the other is scored, not failed.
    EXPECT_EQ(f.evaluations[0].objective, whole.evaluations[0].objective);
    EXPECT_EQ(f.evaluations[0].beta1, whole.evaluations[0].beta1);
    EXPECT_TRUE(f.evaluations[1].completed) << f.evaluations[1].message;
    EXPECT_LT(f.evaluations[1].objective, kFailedRunObjective);
    EXPECT_LE(f.evaluations[1].beta1, reach * (1.0 + 1e-12));
    EXPECT_NE(f.evaluations[1].message.find("runaway"), std::string::npos);
    EXPECT_NE(f.evaluations[1].message.find("beta1 scored up to"), std::string::npos);

    // --status: one provisional fit per grid point, in the grid's order, each the fit's own.
    const std::vector<ProvisionalFit> pf = provisionalFits(s);
    ASSERT_EQ(pf.size(), 2u);
    for (std::size_t g = 0; g < 2; ++g) {
        EXPECT_EQ(pf[g].values, f.evaluations[g].values) << g;
        ASSERT_TRUE(pf[g].joint) << g;
        EXPECT_DOUBLE_EQ(pf[g].joint->beta1, f.evaluations[g].beta1) << g;
        EXPECT_DOUBLE_EQ(pf[g].joint->objective, f.evaluations[g].objective) << g;
    }
    EXPECT_FALSE(pf[0].coverageEndedByFailure);
    EXPECT_TRUE(pf[1].coverageEndedByFailure);
    EXPECT_DOUBLE_EQ(pf[1].coveredBeta1, reach);
    EXPECT_EQ(pf[1].targets[1].endedBecause, failed.message);
    EXPECT_EQ(gridPointLabel(s, pf[1].values), "bonds.tensile_strength = 7000000000");
    // figures.json names each point.
    const nlohmann::json j = nlohmann::json::parse(provisionalFitsJson(s, pf));
    ASSERT_EQ(j.at("seeds").size(), 2u);
    EXPECT_EQ(j.at("seeds").at(1).at("grid_point").at("bonds.tensile_strength").get<double>(), 7e9);
    EXPECT_EQ(j.at("seeds").at(1).at("beta1_m_per_s").get<double>(), pf[1].joint->beta1);
}

TEST_F(CalibrationOnTests, AFittedTestsUnmeasuredOutputTimeIsReadAtTheJointBest) {
    // The paper reports contact points and broken bonds at day 25, past the last measurement:
    // a fitted test's own output times that are not measured are read, not scored. Test R here
    // gains an output time between its measurements, and test U is R without its measurement
    // (the same run, by identity), so U's prediction there is the oracle: the same run, the
    // same half-grain, the same time shift.
    const fs::path dir = s_dir / "unmeasured";
    testsWithAnEditedR(s_dir, dir, "times = [86400.0, 432000.0, 1728000.0]",
                       "times = [86400.0, 432000.0, 1e6, 1728000.0]");
    unmeasuredCopy(dir, "R", "U");
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    const std::string runs = "runs = \"" + (dir / "runs").string() + "\"\n";
    const CalibrationSpec s = onTests(dir, "predict = [\"tU.toml\"]\n" + runs + beta1);
    const std::vector<PlannedRun> planned = plannedRuns(s);
    ASSERT_EQ(planned.size(), 3u);
    ASSERT_EQ(planned[2].identity, planned[1].identity);
    const KeptRuns kept = s.keptRuns();
    for (const PlannedRun& p : planned) ASSERT_TRUE(kept.run(p.scene, p.identity).completed);
    runFixedComponents(s, 1, {}, kept);
    const double asked = 3e-15;
    const std::vector<ProvisionalFit> pf = provisionalFits(s, asked);
    ASSERT_EQ(pf.size(), 1u);
    ASSERT_TRUE(pf[0].joint);
    EXPECT_TRUE(pf[0].targets[0].unmeasured.empty()) << "test B has no unmeasured times";
    const ProvisionalTarget& r = pf[0].targets.at(1);
    ASSERT_EQ(r.points.size(), 3u) << "scored on its measurements only";
    ASSERT_EQ(r.unmeasured.size(), 1u);
    const ProvisionalPoint& u = r.unmeasured[0];
    EXPECT_EQ(u.time, 1e6);
    EXPECT_TRUE(std::isnan(u.measured));
    EXPECT_FALSE(u.closestBeta1);
    EXPECT_EQ(u.coveredBeta1, s.beta1Max) << "the run at the reference reached day 20";
    const auto oracle =
        std::find_if(pf[0].predictions.at(0).points.begin(), pf[0].predictions[0].points.end(),
                     [](const ProvisionalPoint& p) { return p.time == 1e6; });
    ASSERT_NE(oracle, pf[0].predictions[0].points.end());
    ASSERT_TRUE(u.modelAtJoint && oracle->modelAtJoint);
    EXPECT_EQ(*u.modelAtJoint, *oracle->modelAtJoint);
    ASSERT_TRUE(u.modelAtAsked && oracle->modelAtAsked);
    EXPECT_EQ(*u.modelAtAsked, *oracle->modelAtAsked);
    EXPECT_LT(*u.modelAtAsked, *u.modelAtJoint) << "creep: the slower beta1 converges less";
    // Between the measured days 5 and 20 on the monotone creep curve.
    EXPECT_GT(*u.modelAtJoint, *r.points[1].modelAtJoint);
    EXPECT_LT(*u.modelAtJoint, *r.points[2].modelAtJoint);
    ASSERT_TRUE(u.contactsAtJoint && oracle->contactsAtJoint);
    EXPECT_EQ(*u.contactsAtJoint, *oracle->contactsAtJoint);
    EXPECT_EQ(u.stateTime, oracle->stateTime);
    EXPECT_LE(u.stateTime, u.time) << "the state is the run's sample at or before that day";
    EXPECT_GT(u.stateTime, r.points[1].time * 0.5);

    // figures.json's record of the same readings: every day of test R in time order, the
    // unmeasured one with no measurement.
    const nlohmann::json j = nlohmann::json::parse(provisionalFitsJson(s, pf));
    const nlohmann::json& seed = j.at("seeds").at(0);
    EXPECT_EQ(seed.at("beta1_m_per_s").get<double>(), pf[0].joint->beta1);
    const nlohmann::json& tr = seed.at("tests").at("R");
    EXPECT_EQ(tr.at("contact_points_start").get<std::size_t>(), *r.contactsAtStart);
    const nlohmann::json& days = tr.at("days");
    ASSERT_EQ(days.size(), 4u);
    EXPECT_DOUBLE_EQ(days[2].at("day").get<double>(), 1e6 / 86400.0);
    EXPECT_TRUE(days[2].at("measured_m").is_null());
    EXPECT_EQ(days[2].at("grain_m").get<double>(), *u.modelAtJoint);
    EXPECT_EQ(days[2].at("contact_points").get<std::size_t>(), *u.contactsAtJoint);
    EXPECT_EQ(days[2].at("failures").get<std::size_t>(), *u.failuresAtJoint);
    std::size_t byCause = 0;
    for (const auto& [cause, n] : days[2].at("failures_by_cause").items())
        byCause += n.get<std::size_t>();
    EXPECT_EQ(byCause, *u.failuresAtJoint) << "the causes partition the failures";
    EXPECT_EQ(days[3].at("measured_m").get<double>(), r.points[2].measured);
    EXPECT_TRUE(seed.at("predictions").contains("U"));
}

TEST_F(CalibrationOnTests, AFixedComponentKilledPartWayResumesFromItsCheckpoint) {
    // The half-grain of a paper calibration runs for tens of minutes before any trial: it goes
    // through the store like a trial, so a kill costs at most one checkpoint interval, and the
    // resumed run is the uninterrupted one (docs/checkpoints.md).
    const fs::path dir = s_dir / "fixed-resume";
    fs::remove_all(dir);
    const std::string beta1 = "[beta1]\nmin = 1e-15\nmax = 1e-14\nreference = 1e-14\n";
    const CalibrationSpec s = onTests(
        s_dir, "runs = \"" + (dir / "runs").string() + "\"\ncheckpoint_interval = 1e-9\n" + beta1);
    const KeptRuns kept = s.keptRuns();
    const std::string identity = s.fixedComponentIdentity(0);
    RunHooks kill;
    int checkpoints = 0;
    kill.checkpointWritten = [&](const fs::path&) {
        if (++checkpoints == 3) throw std::runtime_error("killed");
    };
    EXPECT_THROW(runFixedComponents(s, 1, dir / "out", kept, kill), std::runtime_error);
    const KeptRunStatus killed = kept.status(identity);
    ASSERT_EQ(killed.state, KeptRunStatus::State::InProgress);
    ASSERT_TRUE(killed.checkpoint);
    EXPECT_GT(killed.checkpoint->time, 0.0) << "killed after its clock started";
    EXPECT_FALSE(fs::exists(dir / "out" / "fixed-B")) << "no outputs of a run that did not end";

    const FixedCurves resumed = runFixedComponents(s, 1, dir / "out", kept);
    EXPECT_EQ(kept.status(identity).state, KeptRunStatus::State::Completed);
    EXPECT_TRUE(fs::exists(dir / "out" / "fixed-B" / "convergence.csv"))
        << "the outputs of the run that completed here";
    const FixedCurves fresh = runFixedComponents(s, 1, {});  // no store: one uninterrupted run
    ASSERT_EQ(resumed.samples.size(), fresh.samples.size());
    ASSERT_EQ(resumed.samples[0].size(), fresh.samples[0].size());
    for (std::size_t i = 0; i < fresh.samples[0].size(); ++i) {
        EXPECT_EQ(resumed.samples[0][i].time, fresh.samples[0][i].time) << i;
        EXPECT_EQ(resumed.samples[0][i].convergence, fresh.samples[0][i].convergence) << i;
    }
}
