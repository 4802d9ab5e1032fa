#pragma once
/// Scenario TOML -> ScenarioSpec. Rejects malformed TOML, unknown tables and keys, wrong types
/// and impossible values with a one-line ScenarioError "FILE: KEY: message".

#include <agedem/scene/ScenarioSpec.hpp>

#include <filesystem>
#include <string_view>

namespace agedem::scene {

/// Parses and validates a scenario file.
ScenarioSpec parseScenarioFile(const std::filesystem::path& file);

/// spec.clock.outputTimes from spec.output (log-spaced times plus the exact ones) and the clock
/// end time; throws ScenarioError naming spec.file and the key when they do not fit.
void setOutputTimes(ScenarioSpec& spec);
/// Same, from text (`file` is only used in messages and to resolve relative output paths).
ScenarioSpec parseScenarioText(std::string_view text, const std::filesystem::path& file);

}  // namespace agedem::scene
