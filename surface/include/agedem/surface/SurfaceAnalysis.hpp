#pragma once
/// The computation behind `agedem surface`: synthesise one self-affine surface and analyse it
/// (roughness, radial PSD and its fit, upper-20 % profile, bearing-area curve, crop statistics);
/// and the data files of that analysis. Pictures are the command's business.

#include <agedem/surface/HeightMap.hpp>
#include <agedem/surface/PowerSpectrum.hpp>
#include <agedem/surface/PsdParameters.hpp>
#include <agedem/surface/Statistics.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace agedem::surface {

/// Where the RMS target applies (reference pitfall 6).
enum class RmsTarget {
    PeriodicField,  ///< the whole periodic square has exactly the target RMS (paper Eq. 7); default
    Crop,           ///< the field is rescaled so the nominal-contact disk (crop) has it instead
};

/// What to synthesise and analyse (all SI).
struct SurfaceAnalysisOptions {
    double rms = 621e-9;     ///< RMS height target, m
    double hurst = 0.8;      ///< Hurst exponent H, dimensionless, (0, 1]
    double rolloff = 0.5e6;  ///< roll-off wavevector q_r, 1/m
    double size = 50e-6;     ///< side L of the periodic square, m
    int grid = 512;          ///< grid points per side
    std::uint64_t seed = 1;  ///< phase seed (std::mt19937_64)
    /// Short-wavelength cutoff q_s, 1/m; 0 = grid Nyquist pi / l (the finest wavelength the
    /// grid carries; coarser particles are handled by carving, not by the spectrum).
    double qs = 0.0;
    /// Radius of the nominal-contact disk centred on the map, m; 0 = L / 2.
    double cropRadius = 0.0;
    RmsTarget rmsTarget = RmsTarget::PeriodicField;
    int psdBins = 40;     ///< log bins of the radial PSD
    int bacLevels = 201;  ///< levels of the bearing-area curve
};

/// One generated surface and its analysis.
struct SurfaceAnalysis {
    SurfaceAnalysisOptions options;
    PsdParameters params;
    HeightMap height;                  ///< m
    double cropCentre = 0.0;           ///< x = y of the crop centre, m
    double cropRadius = 0.0;           ///< m (options.cropRadius, or L / 2)
    double cropScale = 1.0;            ///< factor applied to match the crop RMS (1 for the field)
    double c0 = 0.0;                   ///< C0 of the realised field, m^(2-2H)
    double shortCutoff = 0.0;          ///< q_s used, 1/m
    double realisedShortCutoff = 0.0;  ///< largest retained |q|, 1/m
    double rmsClosedForm = 0.0;        ///< continuum RMS with lower cutoff 2 pi / L, m
    double rmsSlopeSpectral = 0.0;     ///< sqrt of the spectral mean squared slope
    RoughnessMeasures roughness;
    SpectrumWindow fitWindow;
    std::optional<PsdFit> fit;        ///< absent when the window is too narrow (tiny grid)
    RadialPsd radial;                 ///< full profile, up to the realised cutoff
    std::vector<double> radialModel;  ///< model C(q) at radial.q, m^4
    RadialPsd upperRadial;            ///< upper-20 % profile, up to the grid corner
    double upperCutLevel = 0.0;       ///< z_c of the upper-20 % profile, m
    BearingAreaCurve bac;
    CropStatistics crop;
};

/// Generates the surface and analyses it. Throws std::invalid_argument naming the parameter.
SurfaceAnalysis analyseSurface(const SurfaceAnalysisOptions& options);

/// Writes psd.csv, psd_upper20.csv, bac.csv and height_map.dat (gnuplot `matrix` layout, nm,
/// every heightMapStride-th sample) into dir (which must exist). Throws std::runtime_error
/// when a file cannot be written.
void writeSurfaceData(const SurfaceAnalysis& a, const std::filesystem::path& dir,
                      int heightMapStride);

/// Writes the statistics as JSON (rms_m, hurst_fit, c0, mean_m, grid, seed, slopes, curvature,
/// q_s, crop, ...) to file; `files` lists the files written alongside.
void writeSurfaceStats(const SurfaceAnalysis& a, const std::filesystem::path& file,
                       const std::vector<std::string>& files);

}  // namespace agedem::surface
