#pragma once
/// Dotted-key overrides of a scenario file (docs/calibration.md, "Overrides"): the variants of
/// `agedem sweep` and the trial parameters of `agedem calibrate` are a base scene file plus a
/// list of `"corrosion.beta2" = 25.0`-style replacements. They are applied to the parsed TOML
/// of the base file and the result goes through the normal scenario parser, so every override
/// is validated with the same one-line "FILE: KEY: message" errors as a hand-written scene.

#include <agedem/scene/ScenarioSpec.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

namespace agedem::scene {

/// A TOML value an override can set: integer, float, boolean, string or array of numbers.
using OverrideValue = std::variant<std::int64_t, double, bool, std::string, std::vector<double>>;

/// `key` is a dotted path into the scene ("seed", "corrosion.beta2", "geometry.count").
struct Override {
    std::string key;
    OverrideValue value;
};

/// The value as TOML would write it ("3", "25.0", "\"stepped\"", "[1e-06, 2e-06]"); doubles
/// round-trip exactly (17 significant digits).
std::string toText(const OverrideValue& v);
/// "key=value; key=value" (the overrides column of sweep.csv).
std::string describe(const std::vector<Override>& overrides);

/// A scenario file held in memory with overrides applied.
struct SceneSource {
    std::filesystem::path file;  ///< the base scene file (messages, relative paths)
    std::string text;            ///< its text
};

/// Reads a scenario file's text. Throws ScenarioError "FILE: cannot open scenario file".
SceneSource readSceneSource(const std::filesystem::path& file);

/// The base text with the overrides applied, as TOML text. A missing table on the path is
/// created (an override `contacts.friction` on a scene without [contacts] adds the table).
/// Throws ScenarioError "CONTEXT: KEY: message" when the base is not TOML or a path runs
/// through a value that is not a table.
std::string applyOverrides(const SceneSource& base, const std::vector<Override>& overrides,
                           const std::string& context);

/// applyOverrides, then parseScenarioText. A rejected value is reported as
/// "CONTEXT: BASEFILE: KEY: message" so the reader sees both the variant and the key.
ScenarioSpec sceneWithOverrides(const SceneSource& base, const std::vector<Override>& overrides,
                                const std::string& context);

}  // namespace agedem::scene
