#pragma once
/// Runs a calibration keeps on disk (docs/calibration.md, "Kept runs"): a paper-scale trial
/// takes up to hours, so every run of `agedem calibrate` is kept under the calibration's
/// output directory, reused when the same run is asked for again, and resumed from its
/// checkpoint when it was killed before it finished.
///
/// A run is named by its identity: the text of everything that determines its result (the
/// scene text after the overrides, the settings a grain test adds, the agedem version and
/// kKeptRunFormat). DIR/<key>/ holds run.json (the identity and the result, written
/// atomically when the run ends) and, while the run is under way, checkpoint.bin.

#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace agedem::scene {

/// Bumped whenever a kept record can no longer be read or a code change alters what a run
/// computes, so that older records are ignored rather than reused.
inline constexpr int kKeptRunFormat = 2;

/// What a calibration needs of one run.
struct KeptRun {
    bool completed = false;
    /// Stopped where RunHooks::pauseAfterSample asked, at its checkpoint: not kept as a
    /// result (KeptRuns::keep ignores it), and asked for again it resumes from there.
    bool paused = false;
    std::string message;  ///< the clock's message (a stop, a failure), or empty
    std::vector<corrosion::ConvergenceSample> samples;
    /// s of wall time of the run (a resumed run: its clock's, the part before the checkpoint
    /// included; its build, done before that, aside).
    double wallSeconds = 0.0;
    /// How this call obtained it: from run.json, resumed from a checkpoint, run afresh, or
    /// read at a checkpoint that already reaches the pause asked for (nothing ran).
    enum class Source : std::uint8_t { Kept, Resumed, Run, AtCheckpoint } source = Source::Run;
};

/// A record as one line (for gathering over MPI) and back; std::invalid_argument when
/// malformed. The identity travels with it.
std::string encodeKeptRun(const std::string& identity, const KeptRun& run);
std::pair<std::string, KeptRun> decodeKeptRun(const std::string& record);

/// Where a run stands in the store, read without running anything.
struct KeptRunStatus {
    enum class State : std::uint8_t { Completed, Failed, InProgress, NotStarted };
    State state = State::NotStarted;
    std::optional<KeptRun> kept;                 ///< Completed and Failed: the kept record
    std::optional<CheckpointStatus> checkpoint;  ///< InProgress: its last checkpoint
    /// NotStarted: why a checkpoint that is there does not count (it cannot be read, so the
    /// run would start again), or empty.
    std::string note;
};

class KeptRuns {
  public:
    /// dir empty: nothing is kept, every run() runs. checkpointInterval: seconds of wall time
    /// between a running trial's checkpoints (0: none; a killed run then starts again).
    explicit KeptRuns(std::filesystem::path dir = {}, double checkpointInterval = 0.0);

    /// The run of spec named by identity: the kept result when DIR/<key>/run.json holds this
    /// identity, else the run resumed from DIR/<key>/checkpoint.bin, else a fresh run; the
    /// result is kept before it is returned. hooks reach the run (tests interrupt it with
    /// checkpointWritten). A checkpoint that cannot be read is not trusted: the run starts
    /// again (runOrResumeScene). A run that throws its own error is kept as not completed.
    /// `ran`, when given, receives the whole result of a run that ran or resumed here (not of
    /// one read from the store), before it is kept: its outputs can be written from it.
    /// hooks.pauseAfterSample > 0 stops the run there at a checkpoint (one is written even
    /// without a checkpoint interval) and returns it paused, not kept; a run whose checkpoint
    /// already has a sample that far is read there without running.
    KeptRun run(const ScenarioSpec& spec, const std::string& identity, const RunHooks& hooks = {},
                const std::function<void(const RunResult&)>& ran = {}) const;

    /// The kept result of identity, if any (a record of another identity under the same key,
    /// or one that does not parse, is not found).
    std::optional<KeptRun> find(const std::string& identity) const;
    /// Where the run named by identity stands: kept (completed or failed), checkpointed, or
    /// not started (also when nothing is kept).
    KeptRunStatus status(const std::string& identity) const;
    /// Keeps a result obtained elsewhere (another MPI rank's record); a paused run is not a
    /// result and is left to its checkpoint.
    void keep(const std::string& identity, const KeptRun& run) const;

    /// DIR/<16 hex digits of the identity's FNV-1a hash>.
    std::filesystem::path runDir(const std::string& identity) const;
    bool enabled() const { return !m_dir.empty(); }
    const std::filesystem::path& dir() const { return m_dir; }

  private:
    std::filesystem::path m_dir;
    double m_checkpointInterval = 0.0;
};

}  // namespace agedem::scene
