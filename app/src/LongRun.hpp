#pragma once
// Private to agedem_app: what `run` and `resume` share for long runs (docs/checkpoints.md):
// the progress line, the test hook that kills the process after a checkpoint, and the end of a
// run (outputs, the one-line summary, the exit code).

#include <agedem/scene/Checkpoint.hpp>

#include <chrono>
#include <cstddef>
#include <optional>

namespace agedem::app {

/// Progress of a clock run on stderr: on a terminal one line rewritten in place (simulated
/// days, failures, wall time, ETA from the simulated-time progress), otherwise a plain log line
/// every kLogInterval seconds of wall time.
class ProgressLine {
  public:
    ProgressLine();
    ~ProgressLine();
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;

    void update(const corrosion::ClockProgress& p);
    /// Ends the line on a terminal (before any other output).
    void finish();

    static constexpr double kTtyInterval = 0.2;   ///< s between terminal redraws
    static constexpr double kLogInterval = 60.0;  ///< s between log lines

  private:
    bool m_tty;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
    std::optional<std::chrono::steady_clock::time_point> m_last;
    std::optional<double> m_firstTime;  // simulated time at the first report of this process
};

/// Hooks for scene::runSceneWithCheckpoints / resumeScene that drive `progress`, plus the
/// hidden test hook: with AGEDEM_KILL_AFTER_CHECKPOINTS=K in the environment the process kills
/// itself with SIGKILL right after its K-th checkpoint (deterministic kill-and-resume tests).
scene::RunHooks longRunHooks(ProgressLine& progress);

/// Writes the outputs of a finished run, prints the summary and returns the exit code; removes
/// the checkpoint once a completed run's outputs are written.
int finishRun(const scene::ScenarioSpec& spec, const scene::RunResult& run);

}  // namespace agedem::app
