// Kill-and-resume end to end (docs/checkpoints.md): `agedem run` on a quick scene that
// checkpoints at every clean point is killed with SIGKILL right after its k-th checkpoint (the
// AGEDEM_KILL_AFTER_CHECKPOINTS test hook, so the kill point is deterministic); `agedem resume`
// then ends with the summary.json (wall-time keys aside), convergence.csv and failures.csv of an
// uninterrupted run. Bad checkpoints are one-line errors with exit code 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace agedem::app {
namespace {

namespace fs = std::filesystem;

const fs::path kAgedem = fs::path(AGEDEM_BINARY_DIR) / "agedem";
const fs::path kScene = fs::path(AGEDEM_TEST_DATA_DIR) / "resume-block.toml";

fs::path scratchDir(const std::string& name) {
    const fs::path dir = fs::path(AGEDEM_BINARY_DIR) / "resume_test_out" / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir;
}

/// Runs `agedem ARGS` with env prefix; returns the raw wait status. stderr goes to errFile.
int agedem(const std::string& args, const fs::path& errFile, const std::string& env = "") {
    const std::string cmd = env + (env.empty() ? "" : " ") + "'" + kAgedem.string() +
                            "' --log warn " + args + " > /dev/null 2> '" + errFile.string() + "'";
    return std::system(cmd.c_str());
}

int exitCode(int status) {
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Killed by SIGKILL: directly, or as the shell reports its child's death (128 + 9).
bool killedBySigkill(int status) {
    return (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) ||
           exitCode(status) == 128 + SIGKILL;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

/// summary.json without the keys that measure wall time.
nlohmann::json summaryWithoutWallTimes(const fs::path& dir) {
    nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"));
    for (const char* key : {"packing_s", "relax_wall_s", "corrosion_wall_s", "clock_wall_s",
                            "load_application_wall_s"}) {
        EXPECT_TRUE(j.contains(key)) << key;
        j.erase(key);
    }
    return j;
}

void expectSameOutputs(const fs::path& a, const fs::path& b) {
    EXPECT_EQ(summaryWithoutWallTimes(a), summaryWithoutWallTimes(b));
    EXPECT_EQ(slurp(a / "convergence.csv"), slurp(b / "convergence.csv"));
    EXPECT_EQ(slurp(a / "failures.csv"), slurp(b / "failures.csv"));
}

TEST(Resume, KilledRunResumesToTheUninterruptedOutputs) {
    ASSERT_TRUE(fs::exists(kAgedem)) << kAgedem;
    const fs::path full = scratchDir("full"), killed = scratchDir("killed");
    const fs::path err = scratchDir("stderr.txt");
    ASSERT_EQ(exitCode(agedem("run '" + kScene.string() + "' --out '" + full.string() + "'", err)),
              0)
        << slurp(err);
    EXPECT_FALSE(fs::exists(full / "checkpoint.bin"));  // a completed run removes it
    const nlohmann::json summary = nlohmann::json::parse(slurp(full / "summary.json"));
    ASSERT_TRUE(summary["completed"].get<bool>());
    ASSERT_GT(summary["failures_total"].get<int>(), 0);

    // Killed after its 5th checkpoint: no outputs yet, one complete checkpoint.
    const int status = agedem("run '" + kScene.string() + "' --out '" + killed.string() + "'", err,
                              "AGEDEM_KILL_AFTER_CHECKPOINTS=5");
    ASSERT_TRUE(killedBySigkill(status)) << status;
    EXPECT_TRUE(fs::exists(killed / "checkpoint.bin"));
    EXPECT_FALSE(fs::exists(killed / "summary.json"));

    // The resumed run is killed again, then resumed to the end.
    const int again =
        agedem("resume '" + killed.string() + "'", err, "AGEDEM_KILL_AFTER_CHECKPOINTS=7");
    ASSERT_TRUE(killedBySigkill(again)) << again << slurp(err);
    ASSERT_EQ(exitCode(agedem("resume '" + killed.string() + "'", err)), 0) << slurp(err);
    EXPECT_FALSE(fs::exists(killed / "checkpoint.bin"));
    expectSameOutputs(full, killed);
}

/// A grain test's summary.json without its wall-time keys (its own and its components').
nlohmann::json grainSummaryWithoutWallTimes(const fs::path& dir) {
    nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"));
    j.erase("wall_s");
    for (const char* c : {"halfgrain", "contact"})
        for (const char* key : {"clock_wall_s", "packing_s"}) j["components"][c].erase(key);
    return j;
}

// A grain test runs its two components on two threads, each checkpointing into its own
// directory; killed at any checkpoint of either, `agedem resume` finishes both and composes the
// same grain convergence as the uninterrupted test.
TEST(Resume, KilledGrainTestResumesToTheUninterruptedOutputs) {
    const fs::path scene = fs::path(AGEDEM_TEST_DATA_DIR) / "resume-grain.toml";
    const fs::path full = scratchDir("grain_full"), killed = scratchDir("grain_killed");
    const fs::path err = scratchDir("grain_stderr.txt");
    ASSERT_EQ(exitCode(agedem("run '" + scene.string() + "' --out '" + full.string() + "'", err)),
              0)
        << slurp(err);
    const int status = agedem("run '" + scene.string() + "' --out '" + killed.string() + "'", err,
                              "AGEDEM_KILL_AFTER_CHECKPOINTS=6");
    ASSERT_TRUE(killedBySigkill(status)) << status << slurp(err);
    EXPECT_FALSE(fs::exists(killed / "summary.json"));
    ASSERT_EQ(exitCode(agedem("resume '" + killed.string() + "'", err)), 0) << slurp(err);
    EXPECT_EQ(slurp(full / "convergence.csv"), slurp(killed / "convergence.csv"));
    EXPECT_EQ(grainSummaryWithoutWallTimes(full), grainSummaryWithoutWallTimes(killed));
    for (const char* c : {"halfgrain", "contact"}) {
        SCOPED_TRACE(c);
        EXPECT_FALSE(fs::exists(killed / c / "checkpoint.bin"));
        expectSameOutputs(full / c, killed / c);
    }
}

TEST(Resume, MissingOrCorruptCheckpointIsOneLineAndExitCode2) {
    const fs::path dir = scratchDir("bad");
    const fs::path err = scratchDir("bad_stderr.txt");
    fs::create_directories(dir);
    EXPECT_EQ(exitCode(agedem("resume '" + dir.string() + "'", err)), 2);
    std::string msg = slurp(err);
    EXPECT_NE(msg.find((dir / "checkpoint.bin").string()), std::string::npos) << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;

    // A real checkpoint with one byte changed in the middle: the checksum refuses it.
    const int status = agedem("run '" + kScene.string() + "' --out '" + dir.string() + "'", err,
                              "AGEDEM_KILL_AFTER_CHECKPOINTS=2");
    ASSERT_TRUE(killedBySigkill(status)) << status;
    std::string bytes = slurp(dir / "checkpoint.bin");
    ASSERT_GT(bytes.size(), 100u);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
    std::ofstream(dir / "checkpoint.bin", std::ios::binary | std::ios::trunc) << bytes;
    EXPECT_EQ(exitCode(agedem("resume '" + dir.string() + "'", err)), 2);
    msg = slurp(err);
    EXPECT_NE(msg.find("checkpoint.bin: corrupt"), std::string::npos) << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
}

}  // namespace
}  // namespace agedem::app
