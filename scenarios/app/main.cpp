// agedem command-line entry point.
#include <agedem/scenario/Bench.hpp>
#include <agedem/surface/SurfaceCommand.hpp>

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
    CLI::App app{"agedem: accelerated-time bonded-particle DEM for static fatigue"};
    app.require_subcommand(1);

    agedem::scenario::BenchOptions bench;
    auto* benchCmd = app.add_subcommand("bench", "engine throughput (1 and 2 threads)");
    benchCmd->add_option("--particles", bench.particles, "assembly size");
    benchCmd->add_option("--repeats", bench.repeats, "timed repetitions (median reported)");
    benchCmd->add_option("--json", bench.jsonPath, "write the figures as JSON");
    benchCmd->add_option("--seed", bench.seed, "packing seed");

    agedem::surface::SurfaceCommandOptions surf;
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
    if (*benchCmd) return agedem::scenario::runBench(bench);
    if (*surfCmd) {
        surf.rmsTarget = rmsTarget == "crop" ? agedem::surface::RmsTarget::Crop
                                             : agedem::surface::RmsTarget::PeriodicField;
        return agedem::surface::runSurfaceCommand(surf);
    }
    return 0;
}
