#pragma once
/// How the commands turn exceptions into exit codes and one-line messages.

#include <functional>
#include <string>

namespace agedem::app {

/// Runs `body` and returns its exit code; an exception becomes a one line message on stderr,
/// "agedem: [CONTEXT: ]WHAT", and an exit code: scene::ScenarioError (its message already names
/// the file) and std::invalid_argument (engine::ParameterError included) are bad input, 2;
/// scene::RunFailed and any other std::exception (e.g. an output that cannot be written), 1.
int exitCodeOf(const std::string& context, const std::function<int()>& body);

}  // namespace agedem::app
