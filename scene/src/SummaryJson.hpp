#pragma once
// Private to agedem_scene: pieces of summary.json shared by the scene and grain-test writers.

#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <nlohmann/json.hpp>

#include <vector>

namespace agedem::scene {

/// agedem's version (CMake's project version).
inline constexpr const char* kVersion = AGEDEM_VERSION;

/// Convergence (nm) at the whole-day output times, keyed by the day ("1", "5", ...).
nlohmann::json convergenceAtDays(const std::vector<corrosion::ConvergenceSample>& samples);

/// The physical settings a reader of a summary needs to know what was run.
nlohmann::json settingsJson(const ScenarioSpec& spec);

}  // namespace agedem::scene
