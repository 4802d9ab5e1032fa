#pragma once
/// The command line before CLI11 sees it.

#include <string>
#include <string_view>
#include <vector>

namespace agedem::app {

/// The global option that takes a value (`--log LEVEL` or `--log=LEVEL`).
inline constexpr std::string_view kLogOption = "--log";

/// `agedem [GLOBAL OPTIONS] SCENE.toml [RUN OPTIONS]` is shorthand for
/// `agedem [GLOBAL OPTIONS] run SCENE.toml [RUN OPTIONS]`: returns args (args[0] is the program)
/// with "run" inserted before the first argument that is neither an option nor the value of a
/// global option, when that argument names a .toml file. Anything else is returned unchanged.
std::vector<std::string> expandSceneShortcut(std::vector<std::string> args);

}  // namespace agedem::app
