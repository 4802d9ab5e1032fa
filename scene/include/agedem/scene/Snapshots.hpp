#pragma once
/// Snapshots of a running scene at its output samples (docs/outputs.md): the figure data at the
/// start (the t = 0 equilibrium) and at the end, and ParaView files at t = 0, at each exact
/// output time (`[output] times`) and at the end when `[output] paraview = true`.

#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <functional>

namespace agedem::scene {

/// An observer for ClockSettings::sampleObserver that writes into spec.output.dir:
/// platen_contacts_{start,end}.csv, force_chains_{start,end}.csv and, with paraview,
/// paraview/{particles,bonds,contacts}_NNNN.vtu with their .pvd collections. The displacement
/// reference (the t = 0 positions) and the collections' entries are kept in paraview/ so that
/// a resumed run continues the same series. Throws from the observer when it cannot write.
std::function<void(const engine::Simulation&, const corrosion::ConvergenceSample&)>
snapshotObserver(const ScenarioSpec& spec);

}  // namespace agedem::scene
