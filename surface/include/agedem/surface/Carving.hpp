#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <agedem/surface/HeightMap.hpp>

namespace agedem::surface {

/// Which particles of the contact disk survive carving by the rough surface z = S(x, y).
enum class CarveRule {
    /// Keep a particle when its centre lies on or below the surface: z <= S(x, y). Default:
    /// it is unbiased in the mean (a particle straddling a flat surface is kept iff more than
    /// half of it is below), so the carved envelope's mean sits within about one radius above
    /// the datum and the surface's low-wavelength shape is followed most closely.
    CentreBelow,
    /// Keep a particle only when its whole upper hemisphere lies below the surface:
    /// z + sqrt(r^2 - rho^2) <= S on a polar sample of the footprint (centre, rings up to rho = r,
    /// point spacing <= min(r, l) / 8 with l the map spacing; bilinear S). Sampling can miss a
    /// sliver between points (tested: < 1 % of r). Nothing protrudes above S, but the carved
    /// datum drops by about one radius (reference pitfall 9) and thin asperity tips are lost.
    WholeParticleBelow,
};

struct CarveOptions {
    double datumZ = 0.0;      ///< world z of the surface's mean plane h = 0, m
    double mapCentreX = 0.0;  ///< world x of the map centre (L/2, L/2), m
    double mapCentreY = 0.0;  ///< world y of the map centre, m
    CarveRule rule = CarveRule::CentreBelow;
    /// Spacing of the square grid on which the carved top envelope is sampled, m; 0 = half the
    /// smallest particle radius.
    double sampleSpacing = 0.0;
    /// Radius (m) around the map centre inside which the envelope is sampled; 0 = the largest
    /// horizontal centre distance minus two largest radii (keeps the ragged rim out).
    double sampleRadius = 0.0;
};

struct CarveResult {
    std::vector<std::uint8_t> keep;  ///< 1 = particle kept, 0 = removed (input order)
    std::size_t kept = 0;
    std::size_t removed = 0;
    /// Envelope E(x, y) = max over kept particles covering (x, y) of z + sqrt(r^2 - rho^2):
    /// the carved particle surface seen from above, sampled on the grid inside sampleRadius.
    std::size_t samples = 0;           ///< envelope samples covered by some kept particle
    std::size_t uncoveredSamples = 0;  ///< samples with no kept particle above (skipped)
    double envelopeMean = 0.0;         ///< world z, m
    double envelopeRms = 0.0;          ///< RMS of E about its mean, m
    double surfaceMean = 0.0;          ///< mean of S at the same samples (world z), m
    double surfaceRms = 0.0;           ///< RMS of S about its mean at the same samples (target), m
    double correlation = 0.0;          ///< Pearson correlation of E and S over the samples
    double sampleSpacing = 0.0;        ///< used, m
    double sampleRadius = 0.0;         ///< used, m
};

/// Carves a particle disk (centres x, y, z and radii r, all m, equal lengths) with the surface
/// S(x, y) = datumZ + map.heightAt(x - mapCentreX + L/2, y - mapCentreY + L/2) (periodic, so a
/// disk wider than L sees the surface repeat). Throws std::invalid_argument naming the parameter
/// for mismatched lengths or non-positive radii.
[[nodiscard]] CarveResult carveParticles(std::span<const double> x, std::span<const double> y,
                                         std::span<const double> z, std::span<const double> r,
                                         const HeightMap& map, const CarveOptions& options);

/// World height S(x, y) (m) of the surface as carving places it.
[[nodiscard]] double surfaceHeightAt(const HeightMap& map, const CarveOptions& options, double x,
                                     double y);

}  // namespace agedem::surface
