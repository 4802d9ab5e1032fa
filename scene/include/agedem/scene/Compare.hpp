#pragma once
/// The computation behind `agedem compare`: one scene under a ladder of clock settings (a
/// converged reference plus a ladder for each clock), every run's error against the reference
/// and the equal-accuracy ratios. The command formats the table and draws the picture.

#include <agedem/scene/ScenarioRunner.hpp>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace agedem::scene {

/// Thrown when a run cannot go on (e.g. the load application did not converge). what() is
/// one line naming the stage and the reason.
class RunFailed : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// One run of the ladder.
struct LadderRun {
    std::string clock;    ///< "reference", "event" or "stepped"
    std::string setting;  ///< human-readable label of the settings (also in comparison.csv)
    corrosion::ClockSettings settings;
    RunResult result;
    double maxConvergenceError = 0.0;  ///< relative to the reference's final convergence
    double failureTimeError = 0.0;     ///< median relative error; NaN when no bond in common
    /// Wall time of the time integration alone, s: the load application (identical for every
    /// run of the ladder: same scene, same t = 0 relaxation) is excluded.
    double clockSeconds() const;
};

/// The cheapest event run within the accuracy target against one stepped run (indices into
/// Comparison::ladder; absent when no run of one clock reached the target).
struct EqualAccuracy {
    std::string key;  ///< "against_stepped_with_agedem_relaxation" or "against_psc"
    std::optional<std::size_t> event, stepped;
    double relaxationRatio = 0.0;  ///< stepped relaxations / event relaxations
    double wallRatio = 0.0;        ///< stepped clock seconds / event clock seconds
    bool found() const { return event.has_value() && stepped.has_value(); }
};

struct Comparison {
    std::vector<LadderRun> ladder;  ///< front() is the reference
    double loadSeconds = 0.0;       ///< wall time of the shared load application, s
    std::size_t loadFailures = 0;   ///< bonds it broke
    double accuracyTarget = 0.01;   ///< max_convergence_error accepted for the ratios
    std::vector<EqualAccuracy> ratios;
};

/// The ladder for a scene's clock settings `base` (results not yet run; front() is the
/// reference: frozen deformation at a tight trigger and CVODE tolerance).
std::vector<LadderRun> compareLadder(const corrosion::ClockSettings& base, bool quick);

/// Builds and load-applies the scene once, runs every ladder entry from a copy of that
/// equilibrium and writes into outDir (created): curve_*.csv (one per run, as it completes),
/// comparison.csv and comparison_summary.json. Throws ScenarioError when the scene has no
/// [corrosion] table, std::invalid_argument (engine::ParameterError) for bad set-ups and
/// RunFailed when the load application does not converge.
Comparison runComparison(const ScenarioSpec& spec, bool quick, const std::filesystem::path& outDir);

}  // namespace agedem::scene
