#pragma once
/// Runs a scene end to end and writes its outputs; and the shared load application that
/// `agedem compare` (Compare.hpp) runs every ladder entry from.

#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/ScenarioBuilder.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace agedem::scene {

struct RunResult {
    BuildReport build;
    corrosion::ClockReport clock;
    std::vector<engine::BondFailure> failures;  ///< every failure, load application included
    std::uint64_t stateHash = 0;  ///< Simulation::stateHash() of the end state (determinism)
    /// Servo platen travel during the load application (m, positive = towards the model): from
    /// its initial position at the top of the particles (BuildReport::topZ), where it touches
    /// the highest one at zero force, to the t = 0 equilibrium under the full load. The
    /// convergence curve starts after it (README, "Outputs"). NaN when the load application did
    /// not reach an equilibrium.
    double loadApplicationTravel = 0.0;
};

/// RunResult::loadApplicationTravel from the build and the clock's t = 0 equilibrium (the
/// builder's platen faces -z).
double loadApplicationTravel(const BuildReport& build, const corrosion::ClockReport& clock);

/// Builds the scene and runs it: load application, then the clock when the scene has
/// corrosion. Throws ScenarioError / engine::ParameterError for bad set-ups.
RunResult runScene(const ScenarioSpec& spec);

/// A built scene at its t = 0 equilibrium (load application done), to share between runs.
struct LoadedScene {
    BuiltScene scene;
    double seconds = 0.0;      ///< wall time of the load application, s
    std::size_t failures = 0;  ///< bonds broken by it
    bool converged = false;
    std::string message;          ///< the relaxation's, when !converged
    engine::RelaxSettings relax;  ///< the criterion the load was applied with
};

/// Builds the scene and relaxes it under the platen load (spec.clock.relax).
LoadedScene applyLoad(const ScenarioSpec& spec);

/// Runs the clock with `settings` on a copy of `loaded`: bit for bit the result of runScene with
/// spec.clock = settings (the clock's own t = 0 relaxation finds the equilibrium at its first
/// check), with the shared load application's wall time and failures added to the report.
/// settings.relax must equal the one the load was applied with (ParameterError otherwise).
RunResult runFromLoaded(const LoadedScene& loaded, const corrosion::CorrosionLaw& law,
                        const corrosion::ClockSettings& settings);

/// Writes convergence.csv, failures.csv and summary.json into dir (created). Each file is
/// written to a temporary name and renamed, so a crash never leaves a half-written file and
/// earlier results are replaced only by complete new ones.
void writeRunOutputs(const ScenarioSpec& spec, const RunResult& run,
                     const std::filesystem::path& dir);

}  // namespace agedem::scene
