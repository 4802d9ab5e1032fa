#include "ExitCodes.hpp"
#include "LongRun.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/app/Plot.hpp>
#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/Snapshots.hpp>

#include <iostream>
#include <mutex>

namespace agedem::app {

namespace fs = std::filesystem;

namespace {

/// The contact-point and force-chain pictures of a component whose run wrote their data.
void drawSnapshotPictures(const fs::path& dir) {
    if (fs::exists(dir / "platen_contacts_start.csv")) plotContactPoints(dir);
    if (fs::exists(dir / "force_chains_start.csv")) plotForceChains(dir);
}

int finishGrainTest(const scene::GrainTestSpec& spec, const scene::GrainTestResult& result) {
    scene::writeGrainTestOutputs(spec, result);
    plotGrainConvergence(spec.outDir, spec.test.empty() ? fs::path() : spec.outDir / "measured.csv",
                         spec.test);
    drawSnapshotPictures(spec.halfGrain.output.dir);
    drawSnapshotPictures(spec.contact.output.dir);
    const bool completed = result.halfGrain.clock.completed && result.contact.clock.completed;
    std::cout << "agedem: " << spec.name << ": grain = 2 x (half-grain + contact)\n";
    for (const scene::GrainSample& s : result.samples)
        if (s.time > 0.0 && std::abs(s.time / 86400.0 - std::round(s.time / 86400.0)) < 1e-9 &&
            s.time >= 86400.0)
            std::cout << "  day " << std::round(s.time / 86400.0) << ": grain " << s.grain * 1e9
                      << " nm (half-grain " << s.halfGrain * 1e9 << ", contact " << s.contact * 1e9
                      << "), " << s.contactPoints << " contact points\n";
    std::cout << "  wall " << result.wallSeconds << " s; outputs in " << spec.outDir.string()
              << "\n";
    if (!completed) {
        std::cerr << "agedem: a component did not complete: see "
                  << (result.halfGrain.clock.completed ? spec.contact.output.dir
                                                       : spec.halfGrain.output.dir)
                         .string()
                  << "/summary.json\n";
        return 1;
    }
    return 0;
}

/// Both components report into one line; they run on two threads.
scene::RunHooks sharedHooks(ProgressLine& progress, std::mutex& lock) {
    scene::RunHooks hooks = longRunHooks(progress);
    auto inner = hooks.progress;
    hooks.progress = [inner, &lock](const corrosion::ClockProgress& p) {
        const std::lock_guard<std::mutex> guard(lock);
        inner(p);
    };
    return hooks;
}

}  // namespace

int runCommand(const fs::path& sceneFile, const std::string& outOverride) {
    return exitCodeOf(sceneFile.string(), [&] {
        if (scene::isGrainTestFile(sceneFile)) {
            scene::GrainTestSpec spec = scene::parseGrainTestFile(sceneFile);
            if (!outOverride.empty()) {
                spec.outDir = outOverride;
                spec.halfGrain.output.dir = spec.outDir / "halfgrain";
                spec.contact.output.dir = spec.outDir / "contact";
            }
            scene::ensureWritableDirectory(spec.outDir);
            ProgressLine progress;
            std::mutex lock;
            const scene::GrainTestResult result =
                scene::runGrainTest(spec, sharedHooks(progress, lock));
            progress.finish();
            return finishGrainTest(spec, result);
        }
        scene::ScenarioSpec spec = scene::parseScenarioFile(sceneFile);
        if (!outOverride.empty()) spec.output.dir = outOverride;
        scene::ensureWritableDirectory(spec.output.dir);
        ProgressLine progress;
        scene::RunHooks hooks = longRunHooks(progress);
        hooks.observerFor = [](const scene::ScenarioSpec& s) { return scene::snapshotObserver(s); };
        const scene::RunResult run = scene::runSceneWithCheckpoints(spec, hooks);
        progress.finish();
        const int code = finishRun(spec, run);
        drawSnapshotPictures(spec.output.dir);
        return code;
    });
}

int resumeCommand(const fs::path& dir) {
    // Bad checkpoints are ScenarioErrors naming the file: one line, exit code 2.
    return exitCodeOf(dir.string(), [&] {
        ProgressLine progress;
        if (fs::exists(dir / "test.toml")) {
            std::mutex lock;
            scene::GrainTestSpec spec;
            const scene::GrainTestResult result =
                scene::resumeGrainTest(dir, spec, sharedHooks(progress, lock));
            progress.finish();
            return finishGrainTest(spec, result);
        }
        scene::RunHooks hooks = longRunHooks(progress);
        hooks.observerFor = [](const scene::ScenarioSpec& s) { return scene::snapshotObserver(s); };
        const scene::ResumedRun resumed = scene::resumeScene(dir, hooks);
        progress.finish();
        const int code = finishRun(resumed.spec, resumed.run);
        drawSnapshotPictures(resumed.spec.output.dir);
        return code;
    });
}

}  // namespace agedem::app
