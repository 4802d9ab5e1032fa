#pragma once
/// gnuplot: the only place agedem draws pictures. Scripts are always written (so a machine
/// without gnuplot can draw them later); the pictures only when gnuplot is on PATH.

#include <agedem/surface/SurfaceAnalysis.hpp>

#include <filesystem>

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

}  // namespace agedem::app
