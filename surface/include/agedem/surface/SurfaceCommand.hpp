#pragma once

#include <cstdint>
#include <string>

namespace agedem::surface {

/// Where the RMS target applies (reference pitfall 6).
enum class RmsTarget {
    PeriodicField,  ///< the whole periodic square has exactly the target RMS (paper Eq. 7); default
    Crop,           ///< the field is rescaled so the nominal-contact disk (crop) has it instead
};

/// Options of `agedem surface` (all SI). Field names follow the CLI flags.
struct SurfaceCommandOptions {
    double rms = 621e-9;     ///< --rms: RMS height target, m
    double hurst = 0.8;      ///< --hurst: Hurst exponent H, dimensionless, (0, 1]
    double rolloff = 0.5e6;  ///< --rolloff: roll-off wavevector q_r, 1/m
    double size = 50e-6;     ///< --size: side L of the periodic square, m
    int grid = 512;          ///< --grid: grid points per side
    std::uint64_t seed = 1;  ///< --seed: phase seed (std::mt19937_64)
    /// --qs: short-wavelength cutoff q_s, 1/m; 0 = grid Nyquist pi / l (the finest wavelength the
    /// grid carries; coarser particles are handled by carving, not by the spectrum).
    double qs = 0.0;
    /// --crop-radius: radius of the nominal-contact disk centred on the map, m; 0 = L / 2.
    double cropRadius = 0.0;
    RmsTarget rmsTarget = RmsTarget::PeriodicField;  ///< --rms-target field|crop
    std::string outDir = "surface_out";              ///< --out: output directory (created)
    int psdBins = 40;                                ///< log bins of the radial PSD
    int bacLevels = 201;                             ///< levels of the bearing-area curve
    bool plots = true;                               ///< run gnuplot when it is on PATH
};

/// Generates the surface, analyses it and writes into outDir:
///   surface_stats.json  (rms_m, hurst_fit, c0, mean_m, grid, seed, slopes, curvature, q_s, crop)
///   psd.csv, psd_upper20.csv, bac.csv, height_map.dat (plot matrix), surface.gp
///   height_map.png, psd.png, bac.png (paper Figs. 6b and 7) when gnuplot is on PATH; otherwise
///   a one-line warning on stderr and the script is left for later.
/// Returns 0 on success, 2 for invalid parameters (message on stderr), 1 for I/O failures.
int runSurfaceCommand(const SurfaceCommandOptions& options);

}  // namespace agedem::surface
