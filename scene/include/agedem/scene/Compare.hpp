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

/// The equilibrium tolerance a run relaxes to: the relaxation criterion and the servo's force
/// tolerance together (both end a relaxation; docs/physics.md, "Equilibrium criterion").
struct EquilibriumTolerance {
    engine::RelaxSettings relax;   ///< kind and ratio (the rest as the scene's)
    double servoTolerance = 1e-3;  ///< relative platen force error accepted
    bool operator==(const EquilibriumTolerance& o) const {
        return relax == o.relax && servoTolerance == o.servoTolerance;
    }
    std::string label() const;  ///< "max 1e-06, servo 1e-05"
};

/// One run of the ladder.
struct LadderRun {
    /// "reference", "relax" (the reference clock at another equilibrium tolerance: the
    /// relaxation ladder), "event" or "stepped" (the clock ladders, at the scene's tolerance).
    std::string clock;
    std::string setting;  ///< human-readable label of the settings (also in comparison.csv)
    corrosion::ClockSettings settings;
    EquilibriumTolerance tolerance;
    RunResult result;
    /// Relative to the reference's final convergence, against the reference converged in both
    /// knobs: the whole error of this run.
    double maxConvergenceError = 0.0;
    /// The part the equilibrium tolerance causes: the reference clock at this run's tolerance
    /// against the reference.
    double relaxError = 0.0;
    /// The part the clock causes: this run against the reference clock at its own tolerance.
    double clockError = 0.0;
    double failureTimeError = 0.0;  ///< median relative error; NaN when no bond in common
    /// Wall time of the time integration alone, s: the load application (shared by the runs of
    /// one tolerance: same scene, same t = 0 relaxation) is excluded.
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
    std::vector<LadderRun> ladder;        ///< front() is the reference
    EquilibriumTolerance sceneTolerance;  ///< the tolerance of the clock ladders
    double loadSeconds = 0.0;      ///< wall time of the scene tolerance's load application, s
    std::size_t loadFailures = 0;  ///< bonds it broke
    /// clock_error accepted for the ratios: the clocks are compared at equal (the scene's)
    /// equilibrium tolerance, so the part of the error they share is left out.
    double accuracyTarget = 0.01;
    std::vector<EqualAccuracy> ratios;
};

/// The ladder for a scene's clock settings `base` and servo tolerance (results not yet run).
/// front() is the reference, converged in both knobs: frozen deformation at a tight trigger
/// and CVODE tolerance, relaxed to 1/100 of the scene's ratio (max criterion) and servo
/// tolerance. Then the relaxation ladder (the reference clock at looser tolerances, including
/// the scene's own and PFC's mean criterion) and the clock ladders at the scene's tolerance.
std::vector<LadderRun> compareLadder(const corrosion::ClockSettings& base, double servoTolerance,
                                     bool quick);

/// Builds and load-applies the scene once per equilibrium tolerance of the ladder, runs every
/// ladder entry from a copy of its tolerance's equilibrium and writes into outDir (created):
/// curve_*.csv (one per run, as it completes), comparison.csv and comparison_summary.json.
/// Throws ScenarioError when the scene has no [corrosion] table, std::invalid_argument
/// (engine::ParameterError) for bad set-ups and RunFailed when a load application does not
/// converge.
Comparison runComparison(const ScenarioSpec& spec, bool quick, const std::filesystem::path& outDir);

}  // namespace agedem::scene
