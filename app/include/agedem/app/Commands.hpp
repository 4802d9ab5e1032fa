#pragma once
/// The `agedem` subcommands. Each one prints to the terminal and returns the process exit
/// code: 0 success, 1 a run that failed (it did not complete, or could not write its
/// outputs), 2 bad input (one line on stderr naming the file and the key).

#include <agedem/surface/SurfaceAnalysis.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace agedem::app {

/// `agedem SCENE.toml` / `agedem run SCENE.toml [--out DIR]`: runs the scene and writes
/// convergence.csv, failures.csv and summary.json (into outOverride when not empty).
int runCommand(const std::filesystem::path& sceneFile, const std::string& outOverride);

/// `agedem resume DIR`: continues the run whose checkpoint is DIR/checkpoint.bin (written with
/// `[output] checkpoint_interval`, docs/checkpoints.md) and writes the same outputs as the
/// uninterrupted run; 2 when the checkpoint is missing or corrupt (one line naming the file).
int resumeCommand(const std::filesystem::path& dir);

/// `agedem compare SCENE.toml --out DIR [--quick]`: a converged reference plus a ladder of
/// settings for each clock; writes DIR/comparison.csv (clock, setting, wall_s, relaxations,
/// failures, max_convergence_error, failure_time_error, ...), comparison_summary.json,
/// comparison.gp and comparison.png (gnuplot) and the per-run curves.
int compareCommand(const std::filesystem::path& sceneFile, const std::filesystem::path& outDir,
                   bool quick);

/// `agedem sweep SWEEP.toml [--out DIR]` (docs/calibration.md, "Sweeps"): runs every variant
/// of a scene into DIR/NAME/ and writes DIR/sweep.csv; under `mpirun -n N` the variants are
/// shared round-robin by the ranks and rank 0 writes the table. 1 when a variant did not
/// complete, 2 for a bad sweep file or variant (nothing is run or written).
int sweepCommand(const std::filesystem::path& sweepFile, const std::string& outOverride);

/// `agedem calibrate CALIBRATION.toml [--out DIR]` (docs/calibration.md): one fit per seed
/// (shared by the ranks under mpirun), then DIR/calibration.json, evaluations.csv,
/// measured.csv, fitted_curves.dat, calibration.gp and calibration.png (gnuplot). 1 when a seed
/// had no completed run, 2 for a bad calibration file (nothing is run or written).
/// cover (m/s, within the bounds): each run of a fit of beta1 by the time shift stops at a
/// checkpoint once it reaches as far as beta1 = cover needs, and the provisional fit is printed
/// as by --status (docs/calibration.md, "Covering a beta1"); the full fit follows only when
/// every run has completed.
int calibrateCommand(const std::filesystem::path& file, const std::string& outOverride,
                     std::optional<double> cover = std::nullopt);
/// `agedem calibrate --status FILE`: where each run of the calibration stands in its store
/// (kept, in progress at its last checkpoint, not started), running and writing nothing, and for
/// a beta1-only calibration the provisional fit; `--beta1 X` also reads every curve at X. 2 for a
/// bad calibration file, one that keeps no runs, or an X outside the bounds.
int calibrationStatusCommand(const std::filesystem::path& file, const std::string& outOverride,
                             std::optional<double> askedBeta1 = std::nullopt);

/// Options of `agedem bench`.
struct BenchOptions {
    std::size_t particles = 20000;  ///< approximate assembly size (>= 1000)
    int repeats = 5;                ///< timed repetitions; medians are reported (>= 1)
    std::string jsonPath;           ///< also write the figures as JSON here ("" = no)
    std::uint64_t seed = 1;
};

/// `agedem bench`: engine throughput on a bonded assembly, one and two threads in one process.
int runBench(const BenchOptions& options);

/// Options of `agedem surface` (all SI). Field names follow the CLI flags (--rms, --hurst,
/// --rolloff, --size, --grid, --seed, --qs, --crop-radius, --rms-target).
struct SurfaceCommandOptions : surface::SurfaceAnalysisOptions {
    std::string outDir = "surface_out";  ///< --out: output directory (created)
    bool plots = true;                   ///< run gnuplot when it is on PATH
};

/// `agedem surface`: generates the surface, analyses it and writes into outDir:
///   surface_stats.json  (rms_m, hurst_fit, c0, mean_m, grid, seed, slopes, curvature, q_s, crop)
///   psd.csv, psd_upper20.csv, bac.csv, height_map.dat (plot matrix), surface.gp
///   height_map.png, psd.png, bac.png (paper Figs. 6b and 7) when gnuplot is on PATH; otherwise
///   a one-line warning on stderr and the script is left for later.
int runSurfaceCommand(const SurfaceCommandOptions& options);

}  // namespace agedem::app
