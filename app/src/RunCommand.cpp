#include "ExitCodes.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <iostream>

namespace agedem::app {

int runCommand(const std::filesystem::path& sceneFile, const std::string& outOverride) {
    return exitCodeOf(sceneFile.string(), [&] {
        scene::ScenarioSpec spec = scene::parseScenarioFile(sceneFile);
        if (!outOverride.empty()) spec.output.dir = outOverride;
        const scene::RunResult run = scene::runScene(spec);
        scene::writeRunOutputs(spec, run, spec.output.dir);
        const auto& c = run.clock;
        std::cout << "agedem: " << spec.name << ": " << run.build.particles << " particles, "
                  << run.build.bonds << " bonds; " << run.failures.size() << " failures ("
                  << c.loadApplicationFailures << " at load application); final convergence "
                  << (c.samples.empty() ? 0.0 : c.samples.back().convergence)
                  << " m at t = " << (c.samples.empty() ? 0.0 : c.samples.back().time) << " s; "
                  << c.relaxations << " relaxations, clock " << c.wallSeconds
                  << " s; worst servo error " << c.worstServoError << "\n  outputs in "
                  << spec.output.dir.string() << "\n";
        if (!c.completed) {
            std::cerr << "agedem: run did not complete: " << c.message << "\n";
            return 1;
        }
        return 0;
    });
}

}  // namespace agedem::app
