#pragma once
/// Long runs: periodic checkpoints of a running scene and `agedem resume` (docs/checkpoints.md).
///
/// With `[output] checkpoint_interval = S` (seconds of wall time) a run writes DIR/checkpoint.bin
/// at the clock's clean points, at most every S seconds: the scenario file's path and text, the
/// build report, the simulation and the clock's loop state. The file is replaced atomically
/// (written to a temporary sibling, synced, renamed), so the previous checkpoint stays valid
/// until the new one is complete and a kill at any moment leaves one complete checkpoint.
/// resumeScene() continues from it and ends with the outputs of the uninterrupted run.

#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/ScenarioRunner.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <filesystem>
#include <functional>
#include <vector>

namespace agedem::scene {

/// What a long run reports while it runs (app/ prints it; the library never does).
struct RunHooks {
    std::function<void(const corrosion::ClockProgress&)> progress;
    /// Called after each checkpoint file is complete, with its path.
    std::function<void(const std::filesystem::path&)> checkpointWritten;
    /// Makes the observer called at every output sample with the simulation
    /// (ClockSettings::sampleObserver) for the spec being run or resumed, e.g. snapshotObserver.
    std::function<std::function<void(const engine::Simulation&,
                                     const corrosion::ConvergenceSample&)>(const ScenarioSpec&)>
        observerFor;
    /// Applied to the spec that resumeScene() parses from the checkpoint's scenario text, before
    /// anything else: a component of a grain test gets the test's overrides back this way.
    std::function<void(ScenarioSpec&)> adjustSpec;
    /// s: ClockSettings::pauseAfterSample for the run, fresh or resumed (0 = never). A run-time
    /// request, not part of the scene: the run's identity and results do not depend on it.
    double pauseAfterSample = 0.0;
};

/// DIR/checkpoint.bin.
std::filesystem::path checkpointPath(const std::filesystem::path& dir);
/// DIR/checkpoint.unreadable.bin: where runOrResumeScene moves a checkpoint it cannot read
/// before it runs again (a newer or older agedem's, or one cut short), so that nothing is lost.
std::filesystem::path unreadableCheckpointPath(const std::filesystem::path& dir);

/// runScene() with progress reports and, when spec.output.checkpointInterval > 0, checkpoints
/// into spec.output.dir (created). The result is the same as runScene(spec)'s (wall times
/// excepted). Throws ScenarioError when the scenario file cannot be read back for the checkpoint.
RunResult runSceneWithCheckpoints(const ScenarioSpec& spec, const RunHooks& hooks = {});

struct ResumedRun {
    ScenarioSpec spec;  ///< parsed from the text the checkpoint holds, output.dir = the given dir
    RunResult run;
};

/// Continues the run whose checkpoint is in dir, checkpointing on into dir as the run did.
/// Throws ScenarioError naming the file for a missing, truncated, corrupt or foreign checkpoint
/// ("DIR/checkpoint.bin: ...").
ResumedRun resumeScene(const std::filesystem::path& dir, const RunHooks& hooks = {});

/// The run of spec with checkpoints into spec.output.dir, continued from the checkpoint there
/// when there is one: spec replaces the scene the checkpoint holds (a variant's or a trial's
/// overrides are not in its file), so the checkpoint must be of this spec's run, which the
/// caller's directory naming guarantees. A checkpoint that cannot be read is not trusted: the
/// run starts again (logged). `resumed` says which happened.
RunResult runOrResumeScene(const ScenarioSpec& spec, const RunHooks& hooks, bool& resumed);

/// Where a checkpointed run stands, read from DIR/checkpoint.bin without resuming it.
struct CheckpointStatus {
    double time = 0.0;         ///< s, simulated time at the checkpoint
    double endTime = 0.0;      ///< s
    std::size_t failures = 0;  ///< bonds broken since the t = 0 equilibrium
    double convergence = 0.0;  ///< m, at the checkpoint's equilibrium (ConvergenceSample's sign)
    double wallSeconds = 0.0;  ///< s of the clock's wall time up to the checkpoint
    /// The output samples written so far (the t = 0 one first): the first part of the
    /// uninterrupted run's curve, which a calibration can already score (provisionalFits).
    std::vector<corrosion::ConvergenceSample> samples;
};

/// Throws ScenarioError naming the file for a missing, truncated, corrupt or foreign
/// checkpoint, as resumeScene() does.
CheckpointStatus readCheckpointStatus(const std::filesystem::path& dir);

/// Removes DIR/checkpoint.bin (after a completed run's outputs are written).
void removeCheckpoint(const std::filesystem::path& dir);

}  // namespace agedem::scene
