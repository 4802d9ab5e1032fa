#pragma once

#include <vector>

#include <agedem/surface/HeightMap.hpp>

namespace agedem::surface {

/// Real-space roughness measures of a periodic height map.
struct RoughnessMeasures {
    double mean = 0.0;          ///< mean height, m
    double rms = 0.0;           ///< RMS height about the mean (Rq), m
    double skewness = 0.0;      ///< third standardised moment, dimensionless
    double kurtosis = 0.0;      ///< fourth standardised moment (Gaussian: 3), dimensionless
    double min = 0.0;           ///< lowest sample, m
    double max = 0.0;           ///< highest sample, m
    double rmsSlope = 0.0;      ///< sqrt<|grad h|^2>, periodic forward differences, dimensionless
    double rmsLaplacian = 0.0;  ///< sqrt<(lap h)^2>, periodic 5-point stencil, 1/m
    /// RMS mean curvature = rmsLaplacian / 2 (mean curvature ~ lap h / 2 for small slopes), 1/m.
    [[nodiscard]] double rmsCurvature() const { return 0.5 * rmsLaplacian; }
};

[[nodiscard]] RoughnessMeasures roughness(const HeightMap& map);

/// Bearing-area (Abbott-Firestone) curve: fraction of the area whose height exceeds z.
struct BearingAreaCurve {
    std::vector<double> z;              ///< level, m (increasing)
    std::vector<double> fractionAbove;  ///< P(h > z), dimensionless, decreasing from 1 to 0
};

/// BAC at `levels` equally spaced heights from min to max (levels >= 2).
[[nodiscard]] BearingAreaCurve bearingAreaCurve(const HeightMap& map, int levels);

/// Fraction of samples with h > z (z in m).
[[nodiscard]] double fractionAbove(const HeightMap& map, double z);

/// Height z_c (m) with the given fraction of the area above it (the (1 - fraction) quantile of
/// the samples; sample k = floor((1 - fraction) N) of the sorted heights).
[[nodiscard]] double levelWithFractionAbove(const HeightMap& map, double fraction);

/// Upper-part profile used for the paper's Fig. 8 "upper 20 %" PSD. Truncation rule: the cut
/// level z_c is the height with `fraction` (default 0.2) of the area above it (BAC = fraction);
/// the profile is h_u = max(h, z_c) - z_c, i.e. the asperity caps above z_c on a flat floor at
/// 0 elsewhere. Clipping (instead of masking) keeps the field periodic and on the full grid, so
/// the ordinary PSD applies; q = 0 (the caps' mean) is ignored by the PSD. For a Gaussian field
/// z_c = 0.842 sigma. cutLevel receives z_c when not null.
[[nodiscard]] HeightMap upperProfile(const HeightMap& map, double fraction = 0.2,
                                     double* cutLevel = nullptr);

/// Statistics of the samples inside a circle (the nominal contact disk).
struct CropStatistics {
    double centreX = 0.0;        ///< circle centre in map coordinates, m
    double centreY = 0.0;        ///< m
    double radius = 0.0;         ///< m
    double samples = 0.0;        ///< grid samples inside
    double mean = 0.0;           ///< mean height inside, m
    double rms = 0.0;            ///< RMS about the crop mean (Rq of the disk), m
    double rmsAboutDatum = 0.0;  ///< RMS about the field datum z = 0, m
    double skewness = 0.0;       ///< dimensionless
    double min = 0.0;            ///< m
    double max = 0.0;            ///< m
};

/// Samples whose periodic (minimum-image) distance to (cx, cy) is <= radius (all in m, map
/// coordinates). Throws std::invalid_argument if radius <= 0 or no sample is inside.
[[nodiscard]] CropStatistics cropStatistics(const HeightMap& map, double cx, double cy,
                                            double radius);

/// Scales the map about its datum so that the RMS inside the circle (about the crop mean)
/// equals targetRms (m), then shifts it so the crop mean is 0. Use when the RMS target should
/// apply to the nominal contact disk instead of the periodic field. Returns the scale factor.
double matchCropRms(HeightMap& map, double cx, double cy, double radius, double targetRms);

}  // namespace agedem::surface
