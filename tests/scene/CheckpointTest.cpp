// Checkpoints of scenes (docs/checkpoints.md): the [output] checkpoint_interval key, and a run
// resumed in-process from a checkpoint file ends as the uninterrupted runScene() does.
#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <gtest/gtest.h>
#include <agedem/test/SmallScene.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

using namespace agedem::scene;
namespace fs = std::filesystem;

namespace {

// The small bonded box of ScenarioTest.cpp, on the stepped clock for 300 s (the app test covers
// the event clock end to end).
const std::string kScene = applyOverrides({"scene.toml", agedem::test::kSmallScene},
                                          {{"name", std::string("checkpointed")},
                                           {"clock.kind", std::string("stepped")},
                                           {"clock.end_time", 300.0},
                                           {"output.count", std::int64_t{4}}},
                                          "checkpoint test");

std::string withInterval(const std::string& value) {
    return applyOverrides({"scene.toml", kScene},
                          {{"output.checkpoint_interval", std::stod(value)}}, "checkpoint test");
}

std::string errorOf(const std::string& text) {
    try {
        parseScenarioText(text, "scene.toml");
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

TEST(CheckpointKey, IsSecondsOfWallTimeAndPositive) {
    EXPECT_EQ(parseScenarioText(kScene, "scene.toml").output.checkpointInterval, 0.0);
    EXPECT_EQ(parseScenarioText(withInterval("600"), "scene.toml").output.checkpointInterval,
              600.0);
    for (const char* bad : {"0", "-5"}) {
        const std::string e = errorOf(withInterval(bad));
        EXPECT_NE(e.find("scene.toml"), std::string::npos) << e;
        EXPECT_NE(e.find("checkpoint_interval"), std::string::npos) << e;
    }
}

TEST(CheckpointScene, ResumedFromTheLastCheckpointEndsAsTheUninterruptedRun) {
    const fs::path dir = fs::temp_directory_path() / "agedem_test_checkpoint_scene";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path file = dir / "scene.toml";
    std::ofstream(file) << withInterval("1e-9");  // every clean point
    ScenarioSpec spec = parseScenarioFile(file);
    spec.output.dir = dir / "run";

    const RunResult plain = runScene(spec);
    ASSERT_TRUE(plain.clock.completed) << plain.clock.message;

    std::size_t written = 0;
    RunHooks hooks;
    hooks.checkpointWritten = [&](const fs::path& p) {
        EXPECT_EQ(p, checkpointPath(spec.output.dir));
        ++written;
    };
    std::size_t progress = 0;
    hooks.progress = [&](const agedem::corrosion::ClockProgress&) { ++progress; };
    const RunResult checkpointed = runSceneWithCheckpoints(spec, hooks);
    EXPECT_GT(written, 2u);
    EXPECT_GE(progress, written);
    EXPECT_EQ(checkpointed.stateHash, plain.stateHash);

    // The file left behind is the last clean point's: resuming it replays the end of the run.
    const ResumedRun resumed = resumeScene(spec.output.dir);
    EXPECT_EQ(resumed.spec.name, "checkpointed");
    EXPECT_EQ(resumed.spec.file, file);
    EXPECT_EQ(resumed.run.stateHash, plain.stateHash);
    EXPECT_EQ(resumed.run.failures.size(), plain.failures.size());
    ASSERT_EQ(resumed.run.clock.samples.size(), plain.clock.samples.size());
    for (std::size_t k = 0; k < plain.clock.samples.size(); ++k)
        EXPECT_EQ(resumed.run.clock.samples[k].convergence, plain.clock.samples[k].convergence);
    EXPECT_EQ(resumed.run.clock.relaxations, plain.clock.relaxations);
    EXPECT_EQ(resumed.run.build.bonds, plain.build.bonds);
    EXPECT_GT(plain.loadApplicationTravel, 0.0);
    EXPECT_EQ(resumed.run.loadApplicationTravel, plain.loadApplicationTravel);

    // A foreign file in its place is refused, naming it.
    std::ofstream(checkpointPath(spec.output.dir), std::ios::trunc) << "not a checkpoint at all";
    try {
        resumeScene(spec.output.dir);
        FAIL() << "a foreign checkpoint was accepted";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find(checkpointPath(spec.output.dir).string()),
                  std::string::npos)
            << e.what();
    }
}

TEST(CheckpointScene, AnAdaptiveViscousRunResumedMidwayEndsAsTheUninterruptedRun) {
    // The adaptive viscous damping's rate and previous forces are not in a checkpoint: they
    // start afresh in every relaxation, and the clock's checkpoints lie between relaxations, so
    // a run killed at an early checkpoint still resumes to the uninterrupted run's state.
    const fs::path dir = fs::temp_directory_path() / "agedem_test_checkpoint_viscous";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path file = dir / "scene.toml";
    std::ofstream(file) << applyOverrides(
        {"scene.toml", agedem::test::kSmallScene},
        {{"relax.damping", std::string("adaptive-viscous")}, {"output.checkpoint_interval", 1e-9}},
        "checkpoint test");
    ScenarioSpec spec = parseScenarioFile(file);
    ASSERT_EQ(spec.damping, agedem::engine::Damping::AdaptiveViscous);
    spec.output.dir = dir / "run";
    const RunResult plain = runScene(spec);
    ASSERT_TRUE(plain.clock.completed) << plain.clock.message;
    ASSERT_GT(plain.clock.relaxations, 3u);
    // The damping is in use: local damping takes another path.
    ScenarioSpec local = spec;
    local.damping = agedem::engine::Damping::Local;
    EXPECT_NE(runScene(local).stateHash, plain.stateHash);

    std::size_t written = 0;
    RunHooks kill;
    kill.checkpointWritten = [&](const fs::path&) {
        if (++written == 2) throw std::runtime_error("killed");
    };
    EXPECT_THROW(runSceneWithCheckpoints(spec, kill), std::runtime_error);
    const ResumedRun resumed = resumeScene(spec.output.dir);
    EXPECT_EQ(resumed.run.stateHash, plain.stateHash);
    ASSERT_EQ(resumed.run.clock.samples.size(), plain.clock.samples.size());
    for (std::size_t k = 0; k < plain.clock.samples.size(); ++k)
        EXPECT_EQ(resumed.run.clock.samples[k].convergence, plain.clock.samples[k].convergence);
    fs::remove_all(dir);
}

}  // namespace

namespace {

/// Resumes tests/data/NAME/checkpoint.bin (the small bonded block of scenarios/quick, end time
/// 3000 s, killed part-way by an agedem that wrote simulation state VERSION) and checks that it
/// ends in the state of the uninterrupted run. A change to what a run computes makes the second
/// half differ; old checkpoints then stop resuming to anything meaningful, and these fixtures
/// and kOldestReadable go together.
void expectOldCheckpointResumesToTheUninterruptedRun(const std::string& name, int version) {
    const fs::path fixture = fs::path(AGEDEM_SHARED_TEST_DATA_DIR) / name / "checkpoint.bin";
    std::string bytes;
    {
        std::ifstream in(fixture, std::ios::binary);
        ASSERT_TRUE(in) << fixture;
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const std::size_t magic = bytes.find("AAGEMDST");  // the state record, version after it
    ASSERT_NE(magic, std::string::npos);
    ASSERT_EQ(static_cast<int>(bytes.at(magic + 8)), version) << "the fixture's state version";

    const fs::path dir = fs::temp_directory_path() / ("agedem_test_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir / "run");
    fs::copy_file(fixture, dir / "run" / "checkpoint.bin");
    const CheckpointStatus status = readCheckpointStatus(dir / "run");
    EXPECT_GT(status.time, 0.0);
    EXPECT_LT(status.time, status.endTime) << "killed part-way";
    const ResumedRun resumed = resumeScene(dir / "run");
    ASSERT_TRUE(resumed.run.clock.completed) << resumed.run.clock.message;
    ScenarioSpec spec = resumed.spec;
    spec.output.dir = dir / "plain";
    spec.output.checkpointInterval = 0.0;
    const RunResult plain = runScene(spec);
    ASSERT_TRUE(plain.clock.completed) << plain.clock.message;
    EXPECT_GT(plain.clock.failures, status.failures) << "bonds must break after the checkpoint";
    EXPECT_EQ(resumed.run.stateHash, plain.stateHash);
    ASSERT_EQ(resumed.run.clock.samples.size(), plain.clock.samples.size());
    for (std::size_t k = 0; k < plain.clock.samples.size(); ++k)
        EXPECT_EQ(resumed.run.clock.samples[k].convergence, plain.clock.samples[k].convergence);
    fs::remove_all(dir);
}

}  // namespace

TEST(CheckpointScene, ACheckpointOfTheLastStateVersionResumesToTheUninterruptedRun) {
    // Version 3 did not save the model's reach. Such a checkpoint (hours of a calibration run)
    // stays resumable: the reach is found again at the next update, as that agedem did on
    // resuming, and for this model, which has no bonded fragments, the resumed run ends in the
    // uninterrupted run's state.
    expectOldCheckpointResumesToTheUninterruptedRun("checkpoint-state-v3", 3);
}

TEST(CheckpointScene, AVersion4CheckpointResumesBitForBitToTheUninterruptedRun) {
    // Version 4 also saved every bond's axis at its last update, which nothing reads; the
    // reader skips it, and the resumed run is the uninterrupted one.
    expectOldCheckpointResumesToTheUninterruptedRun("checkpoint-state-v4", 4);
}
