// Kept runs (KeptRuns.hpp; docs/calibration.md, "Kept runs"): a run asked for again is read, not
// run; a run killed at a checkpoint resumes to the curve of the uninterrupted run; a record of
// another identity, a corrupt one or a run that throws never passes for the run asked for.
#include <agedem/scene/KeptRuns.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <gtest/gtest.h>
#include <unistd.h>
#include <agedem/test/SmallScene.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

using namespace agedem::scene;
namespace fs = std::filesystem;

namespace {

class KeptRunsTest : public ::testing::Test {
  protected:
    void SetUp() override {
        m_dir = fs::temp_directory_path() /
                ("agedem-kept-runs-" + std::to_string(::getpid()) + "-" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
        std::ofstream(m_dir / "scene.toml") << agedem::test::kSmallScene;
        m_spec = parseScenarioFile(m_dir / "scene.toml");
        m_plain = runScene(m_spec);
        ASSERT_TRUE(m_plain.clock.completed) << m_plain.clock.message;
        ASSERT_GT(m_plain.clock.failures, 0u);  // the run has events to resume across
    }
    void TearDown() override { fs::remove_all(m_dir); }

    void expectThePlainCurve(const KeptRun& run) const {
        EXPECT_TRUE(run.completed) << run.message;
        ASSERT_EQ(run.samples.size(), m_plain.clock.samples.size());
        for (std::size_t k = 0; k < run.samples.size(); ++k) {
            const auto &a = run.samples[k], &b = m_plain.clock.samples[k];
            EXPECT_EQ(a.time, b.time) << k;
            EXPECT_EQ(a.convergence, b.convergence) << k;
            EXPECT_EQ(a.platenForce, b.platenForce) << k;
            EXPECT_EQ(a.failures, b.failures) << k;
            EXPECT_EQ(a.activeBonds, b.activeBonds) << k;
            EXPECT_EQ(a.platenContacts, b.platenContacts) << k;
            EXPECT_EQ(a.failuresByCause, b.failuresByCause) << k;
        }
        // The record must carry causes for that to test anything.
        EXPECT_GT(m_plain.clock.samples.back().failures, 0u);
    }

    fs::path m_dir;
    ScenarioSpec m_spec;
    RunResult m_plain;
};

TEST_F(KeptRunsTest, ARunAskedForAgainIsReadNotRun) {
    const KeptRuns kept(m_dir / "runs");
    const KeptRun first = kept.run(m_spec, "identity A");
    EXPECT_EQ(first.source, KeptRun::Source::Run);
    expectThePlainCurve(first);
    EXPECT_TRUE(fs::exists(kept.runDir("identity A") / "run.json"));

    const KeptRun again = kept.run(m_spec, "identity A");
    EXPECT_EQ(again.source, KeptRun::Source::Kept);
    expectThePlainCurve(again);
    EXPECT_EQ(again.wallSeconds, first.wallSeconds);  // what the run took when it ran
    EXPECT_EQ(again.message, first.message);

    // Another identity is another run, in another directory.
    EXPECT_NE(kept.runDir("identity B"), kept.runDir("identity A"));
    EXPECT_FALSE(kept.find("identity B"));
    EXPECT_EQ(kept.run(m_spec, "identity B").source, KeptRun::Source::Run);

    // Without a directory nothing is kept.
    const KeptRuns none;
    EXPECT_FALSE(none.enabled());
    EXPECT_EQ(none.run(m_spec, "identity A").source, KeptRun::Source::Run);
    EXPECT_FALSE(none.find("identity A"));
}

TEST_F(KeptRunsTest, AKilledRunResumesFromItsCheckpointToTheUninterruptedCurve) {
    const KeptRuns kept(m_dir / "runs", 1e-9);  // a checkpoint at every clean point
    std::size_t written = 0;
    RunHooks kill;
    kill.checkpointWritten = [&](const fs::path&) {
        if (++written == 2) throw std::runtime_error("killed");
    };
    EXPECT_EQ(kept.status("identity").state, KeptRunStatus::State::NotStarted);
    EXPECT_THROW(kept.run(m_spec, "identity", kill), std::runtime_error);
    // An interruption keeps nothing but the checkpoint.
    EXPECT_FALSE(kept.find("identity"));
    ASSERT_TRUE(fs::exists(kept.runDir("identity") / "checkpoint.bin"));
    // Its status is read from the checkpoint: part-way along the uninterrupted run, whose
    // curve passes through the checkpoint's equilibrium at its time.
    const KeptRunStatus going = kept.status("identity");
    ASSERT_EQ(going.state, KeptRunStatus::State::InProgress);
    ASSERT_TRUE(going.checkpoint);
    const CheckpointStatus& c = *going.checkpoint;
    EXPECT_GT(c.time, 0.0);
    EXPECT_LT(c.time, m_spec.clock.endTime);
    EXPECT_EQ(c.endTime, m_spec.clock.endTime);
    EXPECT_LE(c.failures, m_plain.clock.failures);
    EXPECT_GE(c.convergence, 0.0);
    EXPECT_LE(c.convergence, m_plain.clock.samples.back().convergence);

    const KeptRun resumed = kept.run(m_spec, "identity");
    EXPECT_EQ(resumed.source, KeptRun::Source::Resumed);
    expectThePlainCurve(resumed);
    // Kept, and the checkpoint is gone with the finished run.
    EXPECT_FALSE(fs::exists(kept.runDir("identity") / "checkpoint.bin"));
    EXPECT_EQ(kept.run(m_spec, "identity").source, KeptRun::Source::Kept);
    const KeptRunStatus done = kept.status("identity");
    EXPECT_EQ(done.state, KeptRunStatus::State::Completed);
    ASSERT_TRUE(done.kept);
    expectThePlainCurve(*done.kept);
}

TEST_F(KeptRunsTest, APausedRunWaitsAtItsCheckpointAndGoesOnWhenAskedForMore) {
    // No checkpoint interval: the pause writes the one checkpoint it needs.
    const KeptRuns kept(m_dir / "runs");
    const auto& all = m_plain.clock.samples;
    ASSERT_GE(all.size(), 4u);
    const std::size_t m = all.size() / 2;
    RunHooks pause;
    pause.pauseAfterSample = all[m].time;
    int ran = 0;
    const auto count = [&](const RunResult&) { ++ran; };

    const KeptRun first = kept.run(m_spec, "identity", pause, count);
    EXPECT_TRUE(first.paused);
    EXPECT_FALSE(first.completed);
    EXPECT_EQ(first.source, KeptRun::Source::Run);
    ASSERT_EQ(first.samples.size(), m + 1);
    for (std::size_t k = 0; k <= m; ++k)
        EXPECT_EQ(first.samples[k].convergence, all[k].convergence);
    // Not a result: nothing kept but the checkpoint, and keep() refuses it too.
    EXPECT_FALSE(kept.find("identity"));
    kept.keep("identity", first);
    EXPECT_FALSE(kept.find("identity"));
    const KeptRunStatus going = kept.status("identity");
    ASSERT_EQ(going.state, KeptRunStatus::State::InProgress);
    EXPECT_EQ(going.checkpoint->samples.size(), m + 1);

    // Asked for the same or less: read at the checkpoint, nothing runs.
    for (const double t : {all[m].time, all[1].time}) {
        RunHooks again;
        again.pauseAfterSample = t;
        const KeptRun read = kept.run(m_spec, "identity", again, count);
        EXPECT_TRUE(read.paused);
        EXPECT_EQ(read.source, KeptRun::Source::AtCheckpoint);
        EXPECT_EQ(read.samples.size(), m + 1);
    }
    EXPECT_EQ(ran, 1);

    // Asked for more: resumed to the next pause, then without one to the uninterrupted curve.
    RunHooks further;
    further.pauseAfterSample = all[m + 1].time;
    const KeptRun next = kept.run(m_spec, "identity", further, count);
    EXPECT_TRUE(next.paused);
    EXPECT_EQ(next.source, KeptRun::Source::Resumed);
    EXPECT_EQ(next.samples.size(), m + 2);
    const KeptRun whole = kept.run(m_spec, "identity", {}, count);
    EXPECT_EQ(whole.source, KeptRun::Source::Resumed);
    expectThePlainCurve(whole);
    EXPECT_EQ(ran, 3);
    EXPECT_EQ(kept.status("identity").state, KeptRunStatus::State::Completed);
    // A pause asked of a kept run changes nothing.
    const KeptRun done = kept.run(m_spec, "identity", pause);
    EXPECT_EQ(done.source, KeptRun::Source::Kept);
    expectThePlainCurve(done);
}

TEST_F(KeptRunsTest, AnUnreadableCheckpointIsRunAgainNotTrusted) {
    const KeptRuns kept(m_dir / "runs", 1e-9);
    fs::create_directories(kept.runDir("identity"));
    std::ofstream(kept.runDir("identity") / "checkpoint.bin") << "cut short";
    // Reported as not started, with the reason naming the file.
    const KeptRunStatus st = kept.status("identity");
    EXPECT_EQ(st.state, KeptRunStatus::State::NotStarted);
    EXPECT_NE(st.note.find("checkpoint.bin"), std::string::npos) << st.note;
    const KeptRun run = kept.run(m_spec, "identity");
    EXPECT_EQ(run.source, KeptRun::Source::Run);
    expectThePlainCurve(run);
    // It is kept aside, not overwritten: another agedem may still read it.
    std::ifstream aside(unreadableCheckpointPath(kept.runDir("identity")));
    std::string text((std::istreambuf_iterator<char>(aside)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "cut short");
}

TEST_F(KeptRunsTest, ARecordOfAnotherIdentityOrACorruptOneIsNotFound) {
    const KeptRuns kept(m_dir / "runs");
    const KeptRun real = kept.run(m_spec, "identity");
    // A record under this key whose identity differs (a hash collision, or a hand edit).
    KeptRun fake = real;
    fake.samples.back().convergence *= 2.0;
    std::ofstream(kept.runDir("identity") / "run.json", std::ios::trunc)
        << encodeKeptRun("another identity", fake) << "\n";
    EXPECT_FALSE(kept.find("identity"));
    const KeptRun rerun = kept.run(m_spec, "identity");
    EXPECT_EQ(rerun.source, KeptRun::Source::Run);
    expectThePlainCurve(rerun);

    std::ofstream(kept.runDir("identity") / "run.json", std::ios::trunc) << "{\"format\": 1, ";
    EXPECT_FALSE(kept.find("identity"));
    EXPECT_EQ(kept.run(m_spec, "identity").source, KeptRun::Source::Run);

    // A record of an older format is not read either.
    std::string record = encodeKeptRun("identity", real);
    const std::string format = "\"format\":" + std::to_string(kKeptRunFormat);
    ASSERT_NE(record.find(format), std::string::npos) << record;
    record.replace(record.find(format), format.size(), "\"format\":0");
    std::ofstream(kept.runDir("identity") / "run.json", std::ios::trunc) << record << "\n";
    EXPECT_FALSE(kept.find("identity"));
}

TEST_F(KeptRunsTest, ARecordTravelsExactlyAsOneLine) {
    const KeptRuns kept(m_dir / "runs");
    const KeptRun run = kept.run(m_spec, "identity\nwith two lines");
    const std::string record = encodeKeptRun("identity\nwith two lines", run);
    EXPECT_EQ(record.find('\n'), std::string::npos);  // what Ranks::gather needs
    const auto [identity, back] = decodeKeptRun(record);
    EXPECT_EQ(identity, "identity\nwith two lines");
    expectThePlainCurve(back);
    EXPECT_THROW(decodeKeptRun("[1, 2"), std::invalid_argument);

    // Kept on another machine's behalf: found as if run here.
    const KeptRuns elsewhere(m_dir / "elsewhere");
    elsewhere.keep(identity, back);
    ASSERT_TRUE(elsewhere.find(identity));
    expectThePlainCurve(*elsewhere.find(identity));
    EXPECT_FALSE(back.paused);

    // A paused run travels as paused, so that the rank that gathers it does not keep it.
    KeptRun paused = run;
    paused.completed = false;
    paused.paused = true;
    const auto [id2, paused2] = decodeKeptRun(encodeKeptRun("paused", paused));
    EXPECT_TRUE(paused2.paused);
    elsewhere.keep(id2, paused2);
    EXPECT_FALSE(elsewhere.find(id2));
}

TEST_F(KeptRunsTest, ARunThatThrowsIsKeptAsNotCompletedWithItsReason) {
    ScenarioSpec bad = m_spec;
    bad.clock.endTime = -1.0;  // rejected when the clock starts, after the scene is built
    const KeptRuns kept(m_dir / "runs");
    const KeptRun run = kept.run(bad, "bad");
    EXPECT_FALSE(run.completed);
    EXPECT_NE(run.message.find("endTime"), std::string::npos) << run.message;
    const auto found = kept.find("bad");
    ASSERT_TRUE(found);
    EXPECT_FALSE(found->completed);
    EXPECT_EQ(found->message, run.message);
}

}  // namespace
