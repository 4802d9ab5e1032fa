// Grain tests (paper sections 3-4.3): the half-grain and contact-disk builders, the composition
// grain = 2 x (half-grain + one contact), the test file's validation, and quick Tests B and E
// end to end with both clocks (docs/outputs.md, "Grain tests").
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/ScenarioBuilder.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <gtest/gtest.h>
#include <unistd.h>
#include <agedem/test/SmallScene.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace agedem;
using namespace agedem::scene;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = AGEDEM_SHIPPED_SCENES_DIR;

fs::path tempDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("agedem_graintest_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string errorOf(const std::string& text, const fs::path& file) {
    try {
        parseGrainTestText(text, file);
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::vector<std::vector<std::string>> csvRows(const fs::path& p) {
    std::ifstream in(p);
    std::string line;
    std::vector<std::vector<std::string>> rows;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) cells.push_back(c);
        rows.push_back(cells);
    }
    return rows;
}

}  // namespace

TEST(GrainComposition, GrainIsTwiceHalfGrainPlusOneContact) {
    std::vector<corrosion::ConvergenceSample> half(3), contact(3);
    for (int k = 0; k < 3; ++k) {
        half[k].time = contact[k].time = 100.0 * k;
        half[k].convergence = 1e-9 * k;
        contact[k].convergence = 3e-9 * k * k;
        half[k].platenForce = 2.4 * (1.0 + 1e-4 * k);
        contact[k].platenForce = 2.4 * (1.0 - 3e-4 * k);
        half[k].failures = static_cast<std::size_t>(k);
        contact[k].failures = static_cast<std::size_t>(2 * k);
        contact[k].platenContacts = static_cast<std::size_t>(10 + k);
    }
    const auto g = composeGrain(half, 2.4, contact, 2.4);
    ASSERT_EQ(g.size(), 3u);
    for (int k = 0; k < 3; ++k) {
        EXPECT_DOUBLE_EQ(g[k].grain, 2.0 * (1e-9 * k + 3e-9 * k * k));
        EXPECT_EQ(g[k].halfGrain, half[k].convergence);
        EXPECT_EQ(g[k].contact, contact[k].convergence);
        EXPECT_NEAR(g[k].platenForceError, 3e-4 * k, 1e-12);  // the larger of the two
        EXPECT_EQ(g[k].failures, static_cast<std::size_t>(3 * k));
        EXPECT_EQ(g[k].contactPoints, static_cast<std::size_t>(10 + k));
    }
    contact[1].time = 101.0;
    EXPECT_THROW(composeGrain(half, 2.4, contact, 2.4), engine::ParameterError);
    contact.pop_back();
    EXPECT_THROW(composeGrain(half, 2.4, contact, 2.4), engine::ParameterError);
    // A contact that failed after its first output: its curve ends with its last equilibrium
    // (at a time of its own); the grain is composed over the times both reached.
    contact[1].time = 150.0;
    const auto partial = composeGrain(half, 2.4, contact, 2.4, true);
    ASSERT_EQ(partial.size(), 1u);
    EXPECT_EQ(partial[0].time, 0.0);
    contact[1].time = 100.0;
    contact.push_back(contact[1]);
    contact[2].time = 150.0;
    const auto two = composeGrain(half, 2.4, contact, 2.4, true);
    ASSERT_EQ(two.size(), 2u);
    EXPECT_EQ(two[1].time, 100.0);
    EXPECT_THROW(composeGrain(half, 2.4, contact, 2.4), engine::ParameterError)
        << "without a failed component the times must agree";
}

TEST(GrainComposition, AComponentReadBackFromItsOutputsHasItsFailuresCountsAndHash) {
    // A grain test composes its result from its components' outputs (a resumed or swept test
    // too), so what a sweep row reports of it comes from them: failures, counts and state hash
    // must survive the round trip, not read back as zeros.
    const fs::path dir =
        fs::temp_directory_path() / ("agedem-read-back-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "scene.toml") << agedem::test::kSmallScene;
    const ScenarioSpec spec = parseScenarioFile(dir / "scene.toml");
    const RunResult run = runScene(spec);
    ASSERT_TRUE(run.clock.completed) << run.clock.message;
    ASSERT_GT(run.failures.size(), 0u);
    writeRunOutputs(spec, run, dir / "out");
    const RunResult back = readRunOutputs(dir / "out");
    EXPECT_EQ(back.stateHash, run.stateHash);
    EXPECT_EQ(back.build.particles, run.build.particles);
    EXPECT_EQ(back.build.bonds, run.build.bonds);
    EXPECT_EQ(back.clock.relaxations, run.clock.relaxations);
    EXPECT_EQ(back.clock.relaxCycles, run.clock.relaxCycles);
    EXPECT_EQ(back.clock.loadApplicationFailures, run.clock.loadApplicationFailures);
    ASSERT_EQ(back.failures.size(), run.failures.size());
    for (std::size_t k = 0; k < run.failures.size(); ++k) {
        const auto &a = back.failures[k], &b = run.failures[k];
        EXPECT_EQ(a.bond, b.bond) << k;
        EXPECT_EQ(a.particle1, b.particle1) << k;
        EXPECT_EQ(a.particle2, b.particle2) << k;
        EXPECT_EQ(a.cause, b.cause) << k;
        // failures.csv holds ten significant digits.
        EXPECT_NEAR(a.time, b.time, 1e-9 * std::abs(b.time)) << k;
        EXPECT_NEAR(a.sigma, b.sigma, 1e-9 * std::abs(b.sigma)) << k;
        EXPECT_NEAR(a.initialRadius, b.initialRadius, 1e-9 * b.initialRadius) << k;
    }
    ASSERT_EQ(back.clock.samples.size(), run.clock.samples.size());
    fs::remove_all(dir);
}

TEST(GrainTestFile, ComponentsGetTheTestsTimesAndDirectories) {
    const GrainTestSpec g = parseGrainTestFile(kScenes / "testD.toml");
    EXPECT_EQ(g.test, "D");
    EXPECT_EQ(g.halfGrain.clock.outputTimes, g.contact.clock.outputTimes);
    for (const double day : {1.0, 5.0, 20.0, 25.0})
        EXPECT_NE(std::find(g.contact.clock.outputTimes.begin(), g.contact.clock.outputTimes.end(),
                            day * 86400.0),
                  g.contact.clock.outputTimes.end())
            << day;
    EXPECT_EQ(g.halfGrain.output.dir, g.outDir / "halfgrain");
    EXPECT_EQ(g.contact.output.dir, g.outDir / "contact");
    EXPECT_DOUBLE_EQ(g.halfGrain.platen.force, 1.3);
    EXPECT_DOUBLE_EQ(g.contact.platen.force, 1.3);
    // Paper Table 5 at 1.3 N: a = 19.5 um, sigma_tt = 235 MPa (compression-positive).
    EXPECT_DOUBLE_EQ(g.contact.geometry.radius, 19.5e-6);
    ASSERT_TRUE(g.contact.lateral);
    EXPECT_DOUBLE_EQ(g.contact.lateral->stress, 235e6);
    EXPECT_NEAR(g.contact.surface->rms, 577e-9, 1e-15);
    EXPECT_EQ(g.halfGrain.geometry.count, 13080u);
}

TEST(GrainTestFile, AnEmptyTimesListClearsTheComponentsOwnTimes) {
    const std::string head =
        "schema_version = 1\nname = \"short\"\ntest = \"D\"\n[components]\n"
        "halfgrain = \"components/halfgrain-1.3N.toml\"\ncontact = \"components/contact-D.toml\"\n"
        "[clock]\nend_time = 3600.0\n";
    // The components' own paper days lie beyond an hour: kept, they are refused ...
    try {
        parseGrainTestText(head, kScenes / "short.toml");
        ADD_FAILURE() << "accepted output times beyond the end time";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("output.times"), std::string::npos) << e.what();
    }
    // ... and an empty list in the test replaces them: only the log-spaced times remain.
    const GrainTestSpec g =
        parseGrainTestText(head + "[output]\ntimes = []\n", kScenes / "short.toml");
    EXPECT_TRUE(g.settings.times && g.settings.times->empty());
    EXPECT_EQ(g.halfGrain.clock.outputTimes, g.contact.clock.outputTimes);
    EXPECT_EQ(g.contact.clock.outputTimes.back(), 3600.0);
    EXPECT_EQ(g.contact.clock.outputTimes.size(), static_cast<std::size_t>(g.contact.output.count));
}

TEST(GrainTestFile, ErrorsNameTheFileAndTheKey) {
    const fs::path file = kScenes / "testB.toml";
    const std::string good = slurp(file);
    auto with = [&](const std::string& from, const std::string& to) {
        std::string t = good;
        const auto p = t.find(from);
        EXPECT_NE(p, std::string::npos) << from;
        if (p != std::string::npos) t.replace(p, from.size(), to);
        return t;
    };
    EXPECT_EQ(errorOf(good, file), "");
    EXPECT_NE(errorOf(with("[components]", "[components]\ncolour = 1"), file)
                  .find("testB.toml: components.colour: unknown key"),
              std::string::npos);
    EXPECT_NE(errorOf(with("components/contact-B.toml", "components/nope.toml"), file)
                  .find("testB.toml: components.contact: no such file"),
              std::string::npos);
    EXPECT_NE(errorOf(with("end_time = 2.16e6", "end_time = -1"), file)
                  .find("testB.toml: clock.end_time: must be > 0"),
              std::string::npos);
    EXPECT_NE(errorOf(with("convergence_nm = [10, 100, 310]", "convergence_nm = [10, 100]"), file)
                  .find("measured.convergence_nm"),
              std::string::npos);
    EXPECT_NE(
        errorOf(with("times = [86400, 432000, 1728000, 2160000]", "times = [86400, 3e6]"), file)
            .find("output.times: every time must be <= clock.end_time"),
        std::string::npos);
    EXPECT_NE(errorOf(with("schema_version = 1", "schema_version = 3"), file)
                  .find("schema_version: unsupported version 3"),
              std::string::npos);
}

TEST(HalfGrainBuilder, GradedHemisphereOnItsSymmetryPlaneUnderThePlaten) {
    const GrainTestSpec g = parseGrainTestFile(kScenes / "quick" / "testB.toml");
    const ScenarioSpec& s = g.halfGrain;
    const BuiltScene b = buildScene(s);
    const auto& pos = b.sim.particles().position();
    const auto& rad = b.sim.particles().radius();
    EXPECT_EQ(b.report.particles, s.geometry.count);
    const double R = s.geometry.radius;
    double nearSum = 0, farSum = 0;
    int nearN = 0, farN = 0;
    for (std::size_t p = 0; p < pos.size(); ++p) {
        // Dome up, flat face on z = 0: every particle inside the half ball (packing tolerance).
        EXPECT_GE(pos[p].z() - rad[p], -1e-3 * rad[p]);
        EXPECT_LE(pos[p].norm() + rad[p], R * (1.0 + 1e-3));
        const double fromPole = (pos[p] - engine::Vec3(0, 0, R)).norm();
        if (fromPole < 0.3 * R) {
            nearSum += rad[p];
            ++nearN;
        } else if (fromPole > 0.8 * R) {
            farSum += rad[p];
            ++farN;
        }
    }
    ASSERT_GT(nearN, 0);
    ASSERT_GT(farN, 0);
    // Graded: finer at the contact pole than inside (radius_near < radius_far).
    EXPECT_LT(nearSum / nearN, 0.75 * farSum / farN);
    // The base is the symmetry plane (no friction), the platen touches the pole.
    EXPECT_EQ(b.sim.wall(0).normal.z(), 1.0);
    EXPECT_NEAR(b.sim.wall(1).point.z(), b.report.topZ, 0.0);
    EXPECT_GT(b.report.topZ, 0.95 * R);
}

TEST(ContactDiskBuilder, RadiusThicknessCarvedRmsAndLateralArea) {
    const GrainTestSpec g = parseGrainTestFile(kScenes / "quick" / "testE.toml");
    const ScenarioSpec& s = g.contact;
    const BuiltScene b = buildScene(s);
    const auto& pos = b.sim.particles().position();
    const auto& rad = b.sim.particles().radius();
    for (std::size_t p = 0; p < pos.size(); ++p) {
        EXPECT_LE(std::hypot(pos[p].x(), pos[p].y()) + rad[p], s.geometry.radius * 1.001);
        EXPECT_GE(pos[p].z() - rad[p], -1e-3 * rad[p]);
        EXPECT_LE(pos[p].z() + rad[p], s.geometry.height * 1.001);
    }
    EXPECT_LT(b.report.particles, b.report.packedParticles);  // carved
    // The carved top follows the target surface: the envelope's RMS is the surface's at the
    // same samples within the resolution of one particle diameter.
    EXPECT_NEAR(b.report.carvedRms, b.report.surfaceRms, 2.0 * b.report.meanRadius);
    EXPECT_GT(b.report.surfaceRms, 0.3 * s.surface->rms);
    // The side carries the lateral pressure over (most of) its remaining height.
    EXPECT_GT(b.report.lateralArea, 0.0);
    EXPECT_LT(b.report.lateralArea,
              2.0 * std::numbers::pi * s.geometry.radius * s.geometry.height * 1.0001);
    const auto effects = b.sim.effects();
    EXPECT_NE(std::find(effects.begin(), effects.end(), "lateral"), effects.end());
}

TEST(ContactDiskBuilder, HertzRadiusFollowsPaperEquationTwo) {
    // Paper Eqs. 2-3 with Table 4: 1/E* = (1 - 0.17^2)/70 GPa + (1 - 0.3^2)/200 GPa, R = 0.4 mm.
    const HertzSpec h;
    const double invE = (1 - 0.17 * 0.17) / 70e9 + (1 - 0.09) / 200e9;
    for (const double f : {1.3, 2.4})
        EXPECT_NEAR(hertzContactRadius(h, f), std::cbrt(3.0 * f * 0.4e-3 * invE / 4.0), 1e-18);
    // About the paper's 19.0 and 23.3 um (its grain radius is not stated more closely).
    EXPECT_NEAR(hertzContactRadius(h, 1.3), 19.0e-6, 0.6e-6);
    EXPECT_NEAR(hertzContactRadius(h, 2.4), 23.3e-6, 0.6e-6);
    // a scales as F^(1/3).
    EXPECT_NEAR(hertzContactRadius(h, 8.0) / hertzContactRadius(h, 1.0), 2.0, 1e-12);
    // A scene can ask for it instead of a radius, but not for both.
    std::string text = slurp(kScenes / "quick" / "components" / "contact-E.toml");
    const auto p = text.find("radius = 4e-6");
    ASSERT_NE(p, std::string::npos);
    std::string hertz = text;
    hertz.erase(p, 13);  // no geometry.radius: [hertz] sizes the disk
    hertz += "\n[hertz]\ngrain_radius = 0.4e-3\n";
    const ScenarioSpec spec = parseScenarioText(hertz, "h.toml");
    ASSERT_TRUE(spec.geometry.hertz);
    EXPECT_DOUBLE_EQ(spec.geometry.radius, hertzContactRadius(h, spec.platen.force));
    try {
        parseScenarioText(text + "\n[hertz]\n", "h.toml");
        ADD_FAILURE() << "radius and [hertz] together must be rejected";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("h.toml: hertz: give geometry.radius or [hertz]"),
                  std::string::npos)
            << e.what();
    }
}

namespace {

/// Runs a quick test with the given clock kind into dir and checks its outputs.
GrainTestResult runQuick(const std::string& test, corrosion::ClockKind kind, const fs::path& dir) {
    GrainTestSpec g = parseGrainTestFile(kScenes / "quick" / (test + ".toml"));
    g.outDir = dir;
    for (ScenarioSpec* s : {&g.halfGrain, &g.contact}) {
        s->clock.kind = kind;
        s->output.dir = dir / (s == &g.halfGrain ? "halfgrain" : "contact");
    }
    GrainTestResult r = runGrainTest(g);
    writeGrainTestOutputs(g, r);
    return r;
}

void expectOutputsAgreeWithTheSummary(const fs::path& dir, const GrainTestResult& r) {
    const auto rows = csvRows(dir / "convergence.csv");
    ASSERT_GE(rows.size(), 2u);
    const std::vector<std::string> header = {"time_s",        "grain_nm",           "halfgrain_nm",
                                             "contact_nm",    "platen_force_error", "failures",
                                             "contact_points"};
    EXPECT_EQ(rows[0], header);
    ASSERT_EQ(rows.size() - 1, r.samples.size());
    std::ifstream in(dir / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_TRUE(j.at("completed").get<bool>());
    for (std::size_t k = 1; k < rows.size(); ++k) {
        const double t = std::stod(rows[k][0]);
        const double grain = std::stod(rows[k][1]);
        EXPECT_NEAR(grain, 2.0 * (std::stod(rows[k][2]) + std::stod(rows[k][3])),
                    1e-8 * std::max(1.0, std::abs(grain)));
        EXPECT_LT(std::stod(rows[k][4]), 2e-3);  // the servos held their forces
        for (const char* day : {"1", "5", "20", "25"}) {
            if (std::abs(t - 86400.0 * std::stod(day)) < 1e-6) {
                EXPECT_NEAR(j["convergence_nm_at_days"]["grain"][day].get<double>(), grain,
                            1e-6 * std::max(1.0, std::abs(grain)));
            }
        }
    }
    for (const char* day : {"1", "5", "20", "25"})
        EXPECT_TRUE(j["convergence_nm_at_days"]["grain"].contains(day)) << day;
    EXPECT_EQ(j["contact_points"]["start"].get<std::size_t>(), r.samples.front().contactPoints);
    EXPECT_EQ(j["contact_points"]["end"].get<std::size_t>(), r.samples.back().contactPoints);
    EXPECT_GT(r.samples.front().contactPoints, 0u);
    for (const char* c : {"halfgrain", "contact"}) {
        EXPECT_TRUE(j["components"][c].contains("failures_by_cause")) << c;
        EXPECT_TRUE(fs::exists(dir / c / "failures.csv")) << c;
        EXPECT_TRUE(fs::exists(dir / c / "platen_contacts_start.csv")) << c;
        EXPECT_TRUE(fs::exists(dir / c / "force_chains_end.csv")) << c;
    }
}

void expectBothClocksRunTheTest(const std::string& test) {
    {
        const fs::path de = tempDir(test + "_event"), ds = tempDir(test + "_stepped");
        const GrainTestResult ev = runQuick(test, corrosion::ClockKind::Event, de);
        const GrainTestResult st = runQuick(test, corrosion::ClockKind::Stepped, ds);
        expectOutputsAgreeWithTheSummary(de, ev);
        expectOutputsAgreeWithTheSummary(ds, st);
        // Creep: the grain converges, and more at 25 days than at 1 day.
        ASSERT_EQ(ev.samples.size(), st.samples.size());
        EXPECT_GT(ev.samples.back().grain, 0.0);
        EXPECT_GT(ev.samples.back().grain, ev.samples[1].grain);
        // Same load application, so the same start; the two clocks agree on the curve to within
        // what the quick models themselves resolve. The quick Test E disk has 328 particles and a
        // few cascades decide its late curve: its final contact convergence moves by about 20 %
        // with the CVODE tolerance alone (rtol 1e-6, 1e-7, 1e-8 give 200-311 nm), so the bound
        // is 30 %; the compare ladder measures the clocks' accuracy properly.
        EXPECT_EQ(ev.samples.front().grain, st.samples.front().grain);
        const double scale = std::abs(ev.samples.back().grain);
        EXPECT_NEAR(st.samples.back().grain, ev.samples.back().grain, 0.3 * scale)
            << "event " << ev.samples.back().grain << " stepped " << st.samples.back().grain;
        std::printf("%s: grain(25 d) event %.4g nm, stepped %.4g nm; contact points %zu -> %zu\n",
                    test.c_str(), 1e9 * ev.samples.back().grain, 1e9 * st.samples.back().grain,
                    ev.samples.front().contactPoints, ev.samples.back().contactPoints);
    }
}

}  // namespace

TEST(QuickGrainTests, TestBEndToEndWithBothClocks) {
    expectBothClocksRunTheTest("testB");
}

TEST(QuickGrainTests, TestEEndToEndWithBothClocks) {
    expectBothClocksRunTheTest("testE");
}
