#include "ExitCodes.hpp"
#include "LongRun.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/ScenarioParser.hpp>

namespace agedem::app {

int runCommand(const std::filesystem::path& sceneFile, const std::string& outOverride) {
    return exitCodeOf(sceneFile.string(), [&] {
        scene::ScenarioSpec spec = scene::parseScenarioFile(sceneFile);
        if (!outOverride.empty()) spec.output.dir = outOverride;
        ProgressLine progress;
        const scene::RunResult run = scene::runSceneWithCheckpoints(spec, longRunHooks(progress));
        progress.finish();
        return finishRun(spec, run);
    });
}

}  // namespace agedem::app
