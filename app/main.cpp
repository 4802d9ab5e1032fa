// agedem command-line entry point: parses the command line and dispatches to one subcommand.
#include <agedem/app/Arguments.hpp>
#include <agedem/app/Commands.hpp>

#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    // Idle OpenMP workers sleep instead of spinning: on a shared 2-core machine spinning workers
    // made runs several times slower. An explicit OMP_WAIT_POLICY wins.
    setenv("OMP_WAIT_POLICY", "passive", 0);
    // `agedem [--log LEVEL] SCENE.toml` is shorthand for `agedem [--log LEVEL] run SCENE.toml`.
    std::vector<std::string> args = agedem::app::expandSceneShortcut({argv, argv + argc});
    std::vector<char*> cargs;
    for (auto& a : args) cargs.push_back(a.data());
    argc = static_cast<int>(cargs.size());
    argv = cargs.data();

    CLI::App app{"agedem: accelerated-time bonded-particle DEM for static fatigue"};
    app.require_subcommand(1);
    std::string logLevel = "info";
    app.add_option(std::string(agedem::app::kLogOption), logLevel,
                   "log level: trace, debug, info, warn, error")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));

    std::string scene, outDir;
    auto* runCmd = app.add_subcommand("run", "run a scenario (agedem SCENE.toml does the same)");
    runCmd->add_option("scene", scene, "scenario TOML file")->required();
    runCmd->add_option("--out", outDir, "output directory (overrides [output] dir)");

    std::string resumeDir;
    auto* resumeCmd = app.add_subcommand("resume", "continue a killed run from DIR/checkpoint.bin");
    resumeCmd->add_option("dir", resumeDir, "output directory of the run")->required();

    std::string cmpScene, cmpOut;
    bool cmpQuick = false;
    auto* cmpCmd =
        app.add_subcommand("compare", "time-stepped vs event-driven: error against cost");
    cmpCmd->add_option("scene", cmpScene, "scenario TOML file")->required();
    cmpCmd->add_option("--out", cmpOut, "output directory")->required();
    cmpCmd->add_flag("--quick", cmpQuick, "a shorter ladder");

    std::string sweepFile, sweepOut;
    auto* sweepCmd = app.add_subcommand(
        "sweep", "run the variants of a scene (mpirun -n N agedem sweep ... shares them)");
    sweepCmd->add_option("sweep", sweepFile, "sweep TOML file")->required();
    sweepCmd->add_option("--out", sweepOut, "output directory (overrides `out`)");

    std::string calFile, calOut;
    auto* calCmd = app.add_subcommand(
        "calibrate", "fit scene parameters to a measured curve (mpirun shares the seeds)");
    calCmd->add_option("calibration", calFile, "calibration TOML file")->required();
    calCmd->add_option("--out", calOut, "output directory (overrides `out`)");
    bool calStatus = false;
    calCmd->add_flag("--status", calStatus,
                     "where each run stands in the store (kept, in progress, not started); runs "
                     "nothing");
    double calStatusBeta1 = 0.0;
    auto* calBeta1 =
        calCmd->add_option("--beta1", calStatusBeta1,
                           "with --status: also read every curve at this beta1, m/s (within the "
                           "calibration's bounds)");

    double calCoverBeta1 = 0.0;
    auto* calCover = calCmd->add_option(
        "--cover", calCoverBeta1,
        "run each reference run only as far as beta1 = this needs (m/s, within the bounds), "
        "then print the provisional fit; the runs wait at their checkpoints");

    agedem::app::BenchOptions bench;
    auto* benchCmd = app.add_subcommand("bench", "engine throughput (1 and 2 threads)");
    benchCmd->add_option("--particles", bench.particles, "assembly size");
    benchCmd->add_option("--repeats", bench.repeats, "timed repetitions (median reported)");
    benchCmd->add_option("--json", bench.jsonPath, "write the figures as JSON");
    benchCmd->add_option("--seed", bench.seed, "packing seed");

    agedem::app::SurfaceCommandOptions surf;
    auto* surfCmd = app.add_subcommand("surface", "synthesise and analyse a self-affine surface");
    surfCmd->add_option("--rms", surf.rms, "RMS height target, m");
    surfCmd->add_option("--hurst", surf.hurst, "Hurst exponent H in (0, 1]");
    surfCmd->add_option("--rolloff", surf.rolloff, "roll-off wavevector q_r, 1/m");
    surfCmd->add_option("--size", surf.size, "side of the periodic square, m");
    surfCmd->add_option("--grid", surf.grid, "grid points per side");
    surfCmd->add_option("--seed", surf.seed, "phase seed");
    surfCmd->add_option("--qs", surf.qs, "short cutoff q_s, 1/m (0 = grid Nyquist)");
    surfCmd->add_option("--crop-radius", surf.cropRadius, "nominal-contact radius, m (0 = L/2)");
    std::string rmsTarget = "field";
    surfCmd->add_option("--rms-target", rmsTarget, "field|crop: where the RMS target applies")
        ->check(CLI::IsMember({"field", "crop"}));
    surfCmd->add_option("--out", surf.outDir, "output directory")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    spdlog::set_level(spdlog::level::from_str(logLevel));
    if (*runCmd) return agedem::app::runCommand(scene, outDir);
    if (*resumeCmd) return agedem::app::resumeCommand(resumeDir);
    if (*cmpCmd) return agedem::app::compareCommand(cmpScene, cmpOut, cmpQuick);
    if (*sweepCmd) return agedem::app::sweepCommand(sweepFile, sweepOut);
    if (*calCmd) {
        if (*calBeta1 && !calStatus) {
            std::cerr << "agedem: calibrate: --beta1: reads the curves of --status only\n";
            return 2;
        }
        if (*calCover && calStatus) {
            std::cerr << "agedem: calibrate: --cover: runs the calibration; --status runs "
                         "nothing\n";
            return 2;
        }
        const std::optional<double> asked =
            *calBeta1 ? std::optional<double>(calStatusBeta1) : std::nullopt;
        const std::optional<double> cover =
            *calCover ? std::optional<double>(calCoverBeta1) : std::nullopt;
        return calStatus ? agedem::app::calibrationStatusCommand(calFile, calOut, asked)
                         : agedem::app::calibrateCommand(calFile, calOut, cover);
    }
    if (*benchCmd) return agedem::app::runBench(bench);
    if (*surfCmd) {
        surf.rmsTarget = rmsTarget == "crop" ? agedem::surface::RmsTarget::Crop
                                             : agedem::surface::RmsTarget::PeriodicField;
        return agedem::app::runSurfaceCommand(surf);
    }
    return 0;
}
