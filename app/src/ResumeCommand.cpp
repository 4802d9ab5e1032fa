// `agedem resume DIR`: continues the run whose checkpoint is DIR/checkpoint.bin
// (docs/checkpoints.md) and writes the outputs the uninterrupted run would have written.
#include "ExitCodes.hpp"
#include "LongRun.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/scene/Checkpoint.hpp>

namespace agedem::app {

int resumeCommand(const std::filesystem::path& dir) {
    // Bad checkpoints are ScenarioErrors naming the file: one line, exit code 2.
    return exitCodeOf(dir.string(), [&] {
        ProgressLine progress;
        const scene::ResumedRun resumed = scene::resumeScene(dir, longRunHooks(progress));
        progress.finish();
        return finishRun(resumed.spec, resumed.run);
    });
}

}  // namespace agedem::app
