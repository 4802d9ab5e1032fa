#pragma once
/// gnuplot: the only place agedem draws pictures. Scripts are always written (so a machine
/// without gnuplot can draw them later); the pictures only when gnuplot is on PATH.

#include <agedem/surface/SurfaceAnalysis.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace agedem::app {

/// True when an executable `gnuplot` is on PATH.
bool gnuplotAvailable();

/// Writes outDir/comparison.gp (error against wall time, both clocks, from comparison.csv)
/// and draws outDir/comparison.png when gnuplot is available (a log warning otherwise).
void plotComparison(const std::filesystem::path& outDir);

/// Writes dir/surface.gp (height map with the crop circle, radial PSD, bearing-area curve;
/// `heightMapStride` as height_map.dat was written with).
void writeSurfaceScript(const surface::SurfaceAnalysis& a, const std::filesystem::path& dir,
                        int heightMapStride);

/// Runs dir/surface.gp in dir (output in dir/gnuplot.log); true when the pictures were drawn.
/// A one-line warning on stderr when gnuplot is missing or fails.
bool drawSurfacePlots(const std::filesystem::path& dir);

/// One measured grain convergence of a sustained-load test (docs/outputs.md, "Pictures").
struct MeasuredConvergence {
    double days;  ///< time since load application, days
    double nm;    ///< convergence (approach of the platens), nm
};

/// The measured points (1, 5 and 20 days) of test `test` from a CSV with the header
/// `test,...,convergence_1d_nm,convergence_5d_nm,convergence_20d_nm,...` ('#' lines are
/// comments). Empty cells (withheld data) are skipped. Throws std::runtime_error when the file
/// cannot be read, lacks a column or has no row for `test`.
std::vector<MeasuredConvergence> readMeasuredConvergence(const std::filesystem::path& csv,
                                                         const std::string& test);

/// Grain convergence (nm) against time (days, log axis) from dir/convergence.csv (columns found
/// by header name: time_s and grain_nm, and halfgrain_nm, contact_nm when present), with the
/// measured points of test `testLetter` from `measuredCsv` unless it is empty (they are copied
/// to dir/grain_measured.csv so the script stands alone). Writes dir/grain_convergence.gp and
/// draws dir/grain_convergence.png when gnuplot is available; true when drawn. Throws
/// std::runtime_error for a missing convergence.csv or column, or bad measured data.
bool plotGrainConvergence(const std::filesystem::path& dir,
                          const std::filesystem::path& measuredCsv, const std::string& testLetter);

/// Contact points on the servo platen at the start and the end of a run (paper Fig. 11): the
/// rows of dir/platen_contacts_start.csv (red) and dir/platen_contacts_end.csv (blue) as discs
/// whose area is proportional to the contact force, one panel each, on the same scale. Writes
/// dir/contact_points.gp and draws dir/contact_points.png; true when drawn. A missing file
/// leaves its panel empty; throws std::runtime_error when both are missing.
bool plotContactPoints(const std::filesystem::path& dir);

/// Force chains at the start and the end of a run projected on the x-y plane (paper Fig. 12):
/// dir/force_chains_start.csv and dir/force_chains_end.csv as segments whose width grows with
/// the force (five classes of the largest force of both files), the broken bonds of
/// dir/failures.csv on the end panel as points coloured by cause (stress corrosion red, shear
/// blue, others grey). Writes dir/force_chains.gp and draws dir/force_chains.png; true when drawn.
/// Throws std::runtime_error when both force-chain files are missing.
bool plotForceChains(const std::filesystem::path& dir);

/// Fitted against measured convergence (docs/calibration.md): dir/measured.csv as points and
/// one line per seed (and per test, on tests: `targets` names them) from dir/fitted_curves.dat
/// (written by writeCalibrationOutputs, blocks in `seeds` order, targets within), nm against s
/// on a log axis. Writes dir/calibration.gp and draws
/// dir/calibration.png when gnuplot is available; true when drawn.
bool plotCalibration(const std::filesystem::path& dir, const std::vector<std::uint64_t>& seeds,
                     const std::vector<std::string>& targets = {});

}  // namespace agedem::app
