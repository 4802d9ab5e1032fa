// `agedem sweep` and `agedem calibrate` end to end (docs/calibration.md): the table of a sweep
// matches its variants' own outputs, `mpirun -n 2` gives the table of one process, and bad
// sweep and calibration files exit with 2 and leave existing outputs untouched.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace agedem::app {
namespace {

namespace fs = std::filesystem;

const fs::path kAgedem = fs::path(AGEDEM_BINARY_DIR) / "agedem";
const fs::path kData = AGEDEM_SHARED_TEST_DATA_DIR;

fs::path scratchDir(const std::string& name) {
    const fs::path dir = fs::path(AGEDEM_BINARY_DIR) / "sweep_test_out" / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir;
}

/// Runs `[prefix] agedem --log warn ARGS`; returns the exit code (-1 when it did not exit).
int agedem(const std::string& args, const fs::path& errFile, const std::string& prefix = "") {
    const std::string cmd = prefix + (prefix.empty() ? "" : " ") + "'" + kAgedem.string() +
                            "' --log warn " + args + " > /dev/null 2> '" + errFile.string() + "'";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

/// CSV rows split into cells (no quoted cells in these tables' checked columns).
std::vector<std::vector<std::string>> rowsOf(const std::string& csv) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(csv);
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) cells.push_back(cell);
        rows.push_back(cells);
    }
    return rows;
}

/// sweep.csv without its last column (wall_s, the only one that differs between runs).
std::string withoutWallTimes(const std::string& csv) {
    std::istringstream in(csv);
    std::string line, out;
    while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
}

TEST(SweepCommand, TheTableMatchesEachVariantsOwnOutputs) {
    const fs::path out = scratchDir("single");
    const fs::path err = out.string() + ".err";
    ASSERT_EQ(
        agedem("sweep '" + (kData / "sweep-grid.toml").string() + "' --out '" + out.string() + "'",
               err),
        0)
        << slurp(err);
    const auto rows = rowsOf(slurp(out / "sweep.csv"));
    ASSERT_EQ(rows.size(), 1u + 4u);
    ASSERT_EQ(rows[0][0], "name");
    EXPECT_EQ(rows[0][4], "final_convergence_m");
    EXPECT_EQ(rows[0][11], "state_hash");
    const std::vector<std::string> names = {"base", "stepped-seed4", "grid-000", "grid-001"};
    for (std::size_t k = 0; k < names.size(); ++k) {
        SCOPED_TRACE(names[k]);
        const auto& row = rows[k + 1];
        EXPECT_EQ(row[0], names[k]);
        EXPECT_EQ(row[2], "1");  // completed
        const nlohmann::json j = nlohmann::json::parse(slurp(out / names[k] / "summary.json"));
        EXPECT_EQ(row[11], j["state_hash"].get<std::string>());
        const double conv = j["final_convergence_m"].get<double>();  // the table: 10 digits
        EXPECT_NEAR(std::stod(row[4]), conv, 1e-9 * std::abs(conv));
        EXPECT_EQ(std::stoul(row[5]), j["failures_total"].get<std::size_t>());
        EXPECT_EQ(std::stoul(row[7]), j["relaxations"].get<std::size_t>());
    }
    EXPECT_EQ(rows[2][1],
              "\"clock.kind=\"\"stepped\"\"; clock.relax_block=0; clock.step=250.0; "
              "corrosion.beta2=22.0; seed=4\"");
}

#ifdef AGEDEM_MPIEXEC
/// The launcher prefix for two ranks. CI runs as root: Open MPI refuses that unless told, and
/// two ranks may exceed the slots.
std::string mpirunTwoRanks() {
    return std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '") +
           AGEDEM_MPIEXEC + "' -n 2 --oversubscribe";
}

TEST(SweepCommand, TwoMpiRanksGiveTheTableOfOneProcess) {
    const fs::path one = scratchDir("mpi-one"), two = scratchDir("mpi-two");
    const fs::path err = two.string() + ".err";
    const std::string sweep = "sweep '" + (kData / "sweep-grid.toml").string() + "' --out ";
    ASSERT_EQ(agedem(sweep + "'" + one.string() + "'", err), 0) << slurp(err);
    ASSERT_EQ(agedem(sweep + "'" + two.string() + "'", err, mpirunTwoRanks()), 0) << slurp(err);
    const std::string a = slurp(one / "sweep.csv"), b = slurp(two / "sweep.csv");
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(withoutWallTimes(a), withoutWallTimes(b));
    // Each rank wrote its own variants' outputs.
    for (const char* name : {"base", "stepped-seed4", "grid-000", "grid-001"})
        EXPECT_EQ(slurp(one / name / "convergence.csv"), slurp(two / name / "convergence.csv"))
            << name;
}
#endif

TEST(SweepCommand, BadSweepFilesExitWithTwoAndDestroyNothing) {
    const fs::path out = scratchDir("bad");
    fs::create_directories(out);
    std::ofstream(out / "sweep.csv") << "an earlier table\n";
    const fs::path err = out.string() + ".err";
    EXPECT_EQ(agedem("sweep '" + (kData / "sweep-bad-value.toml").string() + "' --out '" +
                         out.string() + "'",
                     err),
              2);
    const std::string message = slurp(err);
    EXPECT_NE(message.find("sweep-bad-value.toml: variant negative-beta2: "), std::string::npos)
        << message;
    EXPECT_NE(message.find("corrosion.beta2: must be >= 0"), std::string::npos) << message;
    EXPECT_EQ(slurp(out / "sweep.csv"), "an earlier table\n");
    EXPECT_FALSE(fs::exists(out / "fine"));  // the good variant did not run either
    EXPECT_EQ(agedem("sweep '" + (kData / "missing.toml").string() + "'", err), 2);
    EXPECT_NE(slurp(err).find("missing.toml: cannot open sweep file"), std::string::npos);
}

TEST(CalibrateCommand, WritesTheFitTheEvaluationsAndThePicture) {
    const fs::path out = scratchDir("calibrate");
    const fs::path err = out.string() + ".err";
    ASSERT_EQ(agedem("calibrate '" + (kData / "calibration-block.toml").string() + "' --out '" +
                         out.string() + "'",
                     err),
              0)
        << slurp(err);
    const nlohmann::json j = nlohmann::json::parse(slurp(out / "calibration.json"));
    const auto& beta1 = j["estimate"]["corrosion.beta1"];
    // The points are the seed-3 curve at beta1 = 1e-10 m/s, rounded.
    EXPECT_NEAR(j["fits"][0]["values"]["corrosion.beta1"].get<double>(), 1e-10, 0.05e-10);
    EXPECT_GT(beta1["spread_log10"].get<double>(), 0.0);  // seeds 3 and 4 differ
    EXPECT_EQ(j["fits"].size(), 2u);
    EXPECT_EQ(j["fits"][0]["residuals_m"].size(), 6u);
    const auto ev = rowsOf(slurp(out / "evaluations.csv"));
    ASSERT_EQ(ev.size(), 1u + 2u);  // one run per seed: beta1 costs no runs
    EXPECT_EQ(ev[0][0], "seed");
    EXPECT_TRUE(fs::exists(out / "calibration.gp"));
    EXPECT_TRUE(fs::exists(out / "seed-3.json"));

    // --status of the finished beta1-only fit: every run kept, and the provisional fit of each
    // seed, every beta1 scored, is the fit itself (Calibration.AProvisionalFit... tests it
    // part-way).
    const fs::path log = out.string() + ".status";
    std::ostringstream call;
    call << "'" << kAgedem.string() << "' calibrate '"
         << (kData / "calibration-block.toml").string() << "' --out '" << out.string()
         << "' --status > '" << log.string() << "' 2> '" << err.string() << "'";
    ASSERT_EQ(std::system(call.str().c_str()), 0) << slurp(err);
    const std::string status = slurp(log);
    EXPECT_NE(status.find("2 of 2 runs kept"), std::string::npos) << status;
    for (const char* seed : {"3", "4"})
        EXPECT_NE(status.find(std::string("provisional fit of seed ") + seed), std::string::npos)
            << status;
    EXPECT_NE(status.find("  scene: every beta1 scored"), std::string::npos) << status;
    std::ostringstream best;
    best << "  the fit: best beta1 " << j["fits"][0]["values"]["corrosion.beta1"].get<double>()
         << " m/s, objective";
    EXPECT_NE(status.find(best.str()), std::string::npos) << best.str() << " in\n" << status;
    EXPECT_EQ(status.find("may be larger"), std::string::npos) << status;
    EXPECT_NE(status.find("model at the joint best"), std::string::npos) << status;

    // --beta1 reads every curve there; outside the bounds, or without --status, it is a one-line
    // error with exit 2 that prints no status and writes nothing.
    const std::string base = "calibrate '" + (kData / "calibration-block.toml").string() +
                             "' --out '" + out.string() + "'";
    const auto before = fs::last_write_time(out / "calibration.json");
    ASSERT_EQ(agedem(base + " --status --beta1 1e-10", err), 0) << slurp(err);
    ASSERT_EQ(agedem(base + " --status --beta1 1e-3", err), 2);
    EXPECT_NE(slurp(err).find("beta1: the asked beta1 0.001 m/s lies outside the bounds"),
              std::string::npos)
        << slurp(err);
    ASSERT_EQ(agedem(base + " --beta1 1e-10", err), 2);
    EXPECT_NE(slurp(err).find("--beta1: reads the curves of --status only"), std::string::npos)
        << slurp(err);
    EXPECT_EQ(fs::last_write_time(out / "calibration.json"), before);
}

TEST(CalibrateCommand, AGridKeepsEveryRunAndASecondCallRunsNone) {
    const fs::path out = scratchDir("calibrate-grid");
    const fs::path err = out.string() + ".err", log = out.string() + ".out";
    const std::string cmd = "calibrate '" + (kData / "calibration-grid-block.toml").string() +
                            "' --out '" + out.string() + "'";
    // --status runs nothing and says where every planned run stands.
    const auto status = [&] {
        std::ostringstream call;
        call << "'" << kAgedem.string() << "' " << cmd << " --status > '" << log.string()
             << "' 2> '" << err.string() << "'";
        EXPECT_EQ(std::system(call.str().c_str()), 0) << slurp(err);
        return slurp(log);
    };
    const std::string before = status();
    EXPECT_NE(before.find("0 of 6 runs kept, 0 in progress"), std::string::npos) << before;
    EXPECT_FALSE(fs::exists(out / "runs"));
    ASSERT_EQ(agedem(cmd, err), 0) << slurp(err);
    const std::string after = status();
    EXPECT_NE(after.find("6 of 6 runs kept, 0 in progress"), std::string::npos) << after;
    EXPECT_NE(after.find("seed 4"), std::string::npos) << after;  // a line per run
    const std::string fit = slurp(out / "calibration.json"),
                      evaluations = slurp(out / "evaluations.csv");
    const nlohmann::json j = nlohmann::json::parse(fit);
    ASSERT_EQ(j["fits"].size(), 2u);
    EXPECT_EQ(j["fits"][0]["evaluations"].get<int>(), 3);  // every grid point
    // beta1 by the time shift at every point: --status reads each point as a provisional fit,
    // and the best point per seed is the fit's.
    EXPECT_NE(after.find("provisional fit of seed 4 at corrosion.beta2 = 24 from the runs so far"),
              std::string::npos)
        << after;
    for (const auto& f : j["fits"]) {
        std::ostringstream best;
        best << "seed " << f["seed"].get<int>()
             << ": best of the 3 of 3 grid points scored so far: corrosion.beta2 = "
             << f["values"]["corrosion.beta2"].get<double>() << ", beta1 ";
        EXPECT_NE(after.find(best.str()), std::string::npos) << best.str() << "\n" << after;
    }
    // Six runs (2 seeds x 3 points), each kept in its own directory.
    std::size_t kept = 0;
    for (const auto& d : fs::directory_iterator(out / "runs"))
        kept += fs::exists(d.path() / "run.json") ? 1 : 0;
    EXPECT_EQ(kept, 6u);

    // Again: every run is read, none is run, and the fit is the same.
    std::ostringstream again;  // built by a stream: GCC 12 warns falsely on a + chain here
    again << "'" << kAgedem.string() << "' " << cmd << " > '" << log.string() << "' 2> '"
          << err.string() << "'";
    ASSERT_EQ(std::system(again.str().c_str()), 0) << slurp(err);
    const std::string printed = slurp(log);
    std::size_t keptLines = 0;
    for (std::size_t at = printed.find("completed (kept, "); at != std::string::npos;
         at = printed.find("completed (kept, ", at + 1))
        ++keptLines;
    EXPECT_EQ(keptLines, 6u) << printed;
    EXPECT_EQ(slurp(out / "calibration.json"), fit);
    // wall_s is what each run took when it ran, so even it is unchanged.
    EXPECT_EQ(slurp(out / "evaluations.csv"), evaluations);

    // Without a store: the same fit, nothing kept.
    const fs::path unkept = scratchDir("calibrate-grid-unkept");
    ASSERT_EQ(agedem("calibrate '" + (kData / "calibration-grid-block-unkept.toml").string() +
                         "' --out '" + unkept.string() + "'",
                     err),
              0)
        << slurp(err);
    EXPECT_FALSE(fs::exists(unkept / "runs"));
    // Nothing kept, nothing to report on: a one-line error naming the key.
    EXPECT_EQ(agedem("calibrate '" + (kData / "calibration-grid-block-unkept.toml").string() +
                         "' --status",
                     err),
              2);
    EXPECT_NE(slurp(err).find("keep_runs"), std::string::npos) << slurp(err);
    nlohmann::json a = nlohmann::json::parse(fit),
                   b = nlohmann::json::parse(slurp(unkept / "calibration.json"));
    a.erase("calibration_file");
    b.erase("calibration_file");
    EXPECT_EQ(a, b);
}

TEST(CalibrateCommand, CoverRunsOnlyAsFarAsABeta1NeedsAndGoesOnFromThereWhenAskedForMore) {
    // docs/calibration.md, "Covering a beta1": with --cover B every run at the reference stops
    // at a checkpoint once it reaches as far as beta1 = B needs; the provisional fit it prints
    // is that of --status; asked again it runs nothing, and without --cover the runs go on from
    // their checkpoints to the fit of a run that never paused.
    const fs::path out = scratchDir("calibrate-cover"), whole = scratchDir("calibrate-cover-whole");
    const fs::path err = out.string() + ".err", log = out.string() + ".out";
    const std::string file = (kData / "calibration-grid-block.toml").string();
    const auto run = [&](const std::string& args) {
        std::ostringstream call;
        call << "'" << kAgedem.string() << "' --log warn calibrate '" << file << "' --out '"
             << out.string() << "' " << args << " > '" << log.string() << "' 2> '" << err.string()
             << "'";
        const int status = std::system(call.str().c_str());
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << slurp(err);
        return slurp(log);
    };
    const auto count = [](const std::string& text, const std::string& what) {
        std::size_t n = 0;
        for (std::size_t at = text.find(what); at != std::string::npos;
             at = text.find(what, at + 1))
            ++n;
        return n;
    };
    // The seeds' best points as --status prints them.
    const auto bestLines = [](const std::string& text) {
        std::string lines;
        std::istringstream in(text);
        for (std::string line; std::getline(in, line);)
            if (line.find(": best of the ") != std::string::npos) lines += line + "\n";
        return lines;
    };

    // Seed 3's runs pause; seed 4's pass their stop first (a completed run, kept as always).
    const std::string covered = run("--cover 1.5e-10");
    const std::size_t paused = count(covered, "covers --cover, paused");
    EXPECT_GE(paused, 1u) << covered;
    EXPECT_EQ(paused + count(covered, ": completed ("), 6u) << covered;
    EXPECT_NE(covered.find(std::to_string(6 - paused) + " of 6 runs kept, " +
                           std::to_string(paused) + " in progress"),
              std::string::npos)
        << covered;
    EXPECT_NE(covered.find("the runs cover beta1 up to 1.5e-10 m/s"), std::string::npos) << covered;
    EXPECT_FALSE(fs::exists(out / "calibration.json"));
    EXPECT_EQ(covered.find("may be larger"), std::string::npos) << covered;
    const std::string status = run("--status");
    EXPECT_EQ(bestLines(status), bestLines(covered)) << covered;

    // Asked for the same again: every paused run is read at its checkpoint, none runs.
    const std::string again = run("--cover 1.5e-10");
    EXPECT_EQ(count(again, "at its checkpoint, "), paused) << again;

    // Without --cover: resumed to the end, kept, and the fit of the runs that never paused,
    // which the paused ones already gave at every grid point.
    const std::string rest = run("");
    EXPECT_EQ(count(rest, "completed (resumed, "), paused) << rest;
    ASSERT_EQ(agedem("calibrate '" + file + "' --out '" + whole.string() + "'", err), 0)
        << slurp(err);
    nlohmann::json a = nlohmann::json::parse(slurp(out / "calibration.json")),
                   b = nlohmann::json::parse(slurp(whole / "calibration.json"));
    ASSERT_EQ(a["fits"].size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(a["fits"][k]["values"], b["fits"][k]["values"]) << k;
        EXPECT_EQ(a["fits"][k]["objective"], b["fits"][k]["objective"]) << k;
        EXPECT_EQ(a["fits"][k]["residuals_m"], b["fits"][k]["residuals_m"]) << k;
    }
    EXPECT_EQ(bestLines(run("--status")), bestLines(covered));

    // Bad --cover: a one-line error, exit 2, nothing run or written.
    const auto before = fs::last_write_time(out / "calibration.json");
    const std::string cmd = "calibrate '" + file + "' --out '" + out.string() + "'";
    EXPECT_EQ(agedem(cmd + " --cover 1e-9", err), 2);
    EXPECT_NE(slurp(err).find("--cover: 1e-09 m/s lies outside the calibration's beta1 bounds"),
              std::string::npos)
        << slurp(err);
    EXPECT_EQ(agedem(cmd + " --cover 1e-10 --status", err), 2);
    EXPECT_NE(slurp(err).find("--cover: runs the calibration"), std::string::npos) << slurp(err);
    const fs::path unkept = (kData / "calibration-grid-block-unkept.toml");
    EXPECT_EQ(agedem("calibrate '" + unkept.string() + "' --out '" + out.string() +
                         "-unkept' --cover 1e-10",
                     err),
              2);
    EXPECT_NE(slurp(err).find("keeps no runs"), std::string::npos) << slurp(err);
    EXPECT_FALSE(fs::exists(out.string() + "-unkept"));
    EXPECT_EQ(fs::last_write_time(out / "calibration.json"), before);
}

TEST(CalibrateCommand, OnTestsTheFixedComponentsShareTheCoresWithTheTrials) {
    // The fixed half-grains of a calibration on tests depend on nothing, and the trials need
    // their curves only to be scored: they go into the pool of planned runs (a line each, kept,
    // their outputs in OUT/fixed-NAME) instead of running one after another before any trial.
    // The fit must be the one of the path that runs them first (no store).
    const fs::path out = scratchDir("calibrate-on-tests");
    fs::create_directories(out);
    const fs::path quick = fs::path(AGEDEM_SHIPPED_SCENES_DIR) / "quick";
    // Two tests whose half-grains differ (Test E's components at another seed): two distinct
    // fixed components, and two trials.
    const auto test = [&](const std::string& letter, const std::string& extra) {
        std::ifstream in(quick / ("test" + letter + ".toml"));
        std::ostringstream text;
        text << in.rdbuf();
        std::string t = text.str();
        for (const std::string c : {"components/halfgrain.toml", "components/contact-B.toml",
                                    "components/contact-E.toml"}) {
            const std::size_t at = t.find("\"" + c + "\"");
            if (at != std::string::npos) t.replace(at + 1, c.size(), (quick / c).string());
        }
        const std::size_t table = t.find("[components]\n");
        t.insert(table + 13, extra);
        std::ofstream(out / ("t" + letter + ".toml")) << t;
    };
    test("B", "");
    test("E", "seed = 7\n");
    const std::string head =
        "schema_version = 1\ntests = [\"tB.toml\", \"tE.toml\"]\ncomponent = \"contact\"\n"
        "concurrent = 2\nthreads_per_run = 1\nstop_factor = 0\n"
        "[beta1]\nmin = 1e-15\nmax = 1e-13\nreference = 1e-13\n";
    std::ofstream(out / "kept.toml") << "runs = \"runs\"\n" << head;
    std::ofstream(out / "unkept.toml") << "keep_runs = false\n" << head;
    const fs::path err = out / "err", log = out / "log";
    std::ostringstream call;
    call << "cd '" << out.string() << "' && '" << kAgedem.string()
         << "' calibrate kept.toml --out kept > '" << log.string() << "' 2> '" << err.string()
         << "'";
    ASSERT_EQ(std::system(call.str().c_str()), 0) << slurp(err);
    const std::string printed = slurp(log);
    for (const char* name : {"B", "E"}) {
        EXPECT_NE(printed.find(std::string("calibrate: fixed half-grain of test ") + name +
                               ": completed ("),
                  std::string::npos)
            << printed;
        EXPECT_TRUE(fs::exists(out / "kept" / (std::string("fixed-") + name) / "convergence.csv"))
            << name;
    }
    // A beta1-only fit on tests also writes the Figs. 11 and 12 counts at the fitted beta1.
    {
        const nlohmann::json cal = nlohmann::json::parse(slurp(out / "kept" / "calibration.json"));
        const nlohmann::json fig = nlohmann::json::parse(slurp(out / "kept" / "figures.json"));
        const nlohmann::json& seed = fig.at("seeds").at(0);
        EXPECT_EQ(seed.at("beta1_m_per_s").get<double>(),
                  cal.at("fits").at(0).at("values").at("corrosion.beta1").get<double>());
        for (const char* name : {"B", "E"}) {
            // Every measured day is covered at the fit (an unmeasured later one may not be).
            std::size_t measured = 0;
            for (const nlohmann::json& d : seed.at("tests").at(name).at("days")) {
                if (d.at("measured_m").is_null()) continue;
                ++measured;
                EXPECT_TRUE(d.contains("grain_m")) << name << " " << d.dump();
                EXPECT_TRUE(d.contains("contact_points")) << name << " " << d.dump();
                EXPECT_TRUE(d.contains("failures_by_cause")) << name << " " << d.dump();
            }
            EXPECT_GT(measured, 0u) << name;
        }
    }
    std::ostringstream status;
    status << "cd '" << out.string() << "' && '" << kAgedem.string()
           << "' calibrate kept.toml --out kept --status > '" << log.string() << "' 2> '"
           << err.string() << "'";
    ASSERT_EQ(std::system(status.str().c_str()), 0) << slurp(err);
    EXPECT_NE(slurp(log).find("4 of 4 runs kept"), std::string::npos) << slurp(log);

    ASSERT_EQ(agedem("calibrate '" + (out / "unkept.toml").string() + "' --out '" +
                         (out / "unkept").string() + "'",
                     err),
              0)
        << slurp(err);
    nlohmann::json a = nlohmann::json::parse(slurp(out / "kept" / "calibration.json")),
                   b = nlohmann::json::parse(slurp(out / "unkept" / "calibration.json"));
    a.erase("calibration_file");
    b.erase("calibration_file");
    EXPECT_EQ(a, b);
    EXPECT_FALSE(fs::exists(out / "unkept" / "figures.json")) << "no store to read them from";
}

#ifdef AGEDEM_MPIEXEC
TEST(CalibrateCommand, AGridOnTwoMpiRanksGivesTheFitOfOneProcess) {
    const fs::path one = scratchDir("calibrate-grid-one"), two = scratchDir("calibrate-grid-two");
    const fs::path err = two.string() + ".err";
    const std::string cmd =
        "calibrate '" + (kData / "calibration-grid-block.toml").string() + "' --out ";
    ASSERT_EQ(agedem(cmd + "'" + one.string() + "'", err), 0) << slurp(err);
    ASSERT_EQ(agedem(cmd + "'" + two.string() + "'", err, mpirunTwoRanks()), 0) << slurp(err);
    const std::string a = slurp(one / "calibration.json"), b = slurp(two / "calibration.json");
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b);
    EXPECT_EQ(slurp(one / "fitted_curves.dat"), slurp(two / "fitted_curves.dat"));
    // Rank 0 keeps the other rank's runs too: all six, as one process does.
    std::size_t kept = 0;
    for (const auto& d : fs::directory_iterator(two / "runs"))
        kept += fs::exists(d.path() / "run.json") ? 1 : 0;
    EXPECT_EQ(kept, 6u);
}
#endif

TEST(CalibrateCommand, BadCalibrationFilesExitWithTwoAndDestroyNothing) {
    const fs::path out = scratchDir("calibrate-bad");
    fs::create_directories(out);
    std::ofstream(out / "calibration.json") << "{}\n";
    const fs::path err = out.string() + ".err";
    EXPECT_EQ(agedem("calibrate '" + (kData / "calibration-bad.toml").string() + "' --out '" +
                         out.string() + "'",
                     err),
              2);
    EXPECT_NE(slurp(err).find("calibration-bad.toml: parameter[0].key: corrosion.beta1 is fitted "
                              "by the time shift"),
              std::string::npos)
        << slurp(err);
    EXPECT_EQ(slurp(out / "calibration.json"), "{}\n");
    EXPECT_FALSE(fs::exists(out / "evaluations.csv"));
}

}  // namespace
}  // namespace agedem::app
