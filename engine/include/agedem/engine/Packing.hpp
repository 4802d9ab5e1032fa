#pragma once
/// Seeded, deterministic polydisperse sphere packings in a box, a z-cylinder or a hemisphere,
/// with a prescribed radius field: the first half of PFC-style material genesis (Potyondy &
/// Cundall 2004, section 3.1: compact, install a low isotropic stress, then bond). Bonding is
/// left to Simulation::bondNeighbours(material, stats.gapTolerance).
///
/// Algorithm (Packing.cpp, one function per phase; FIRE in packing/FireMinimiser): particles
/// are drawn by rejection sampling with a number density
/// proportional to 1 / r(x)^3 (so the local solid fraction is uniform under a graded field),
/// then grown uniformly from a loose state while a soft repulsive energy (harmonic in the
/// overlap, domain boundaries as soft walls) is minimised with FIRE (Bitzek et al. 2006,
/// PRL 97 170201). Growth is servo-controlled to a small mean overlap (the "installed isotropic
/// stress" of PFC genesis, here a jammed state at low pressure), and finally every radius is
/// shrunk by one common factor so that the largest residual overlap is below
/// maxOverlapFraction. All radii therefore carry one common scale factor relative to the
/// nominal field (reported as PackingStats::radiusScale).
///
/// Determinism: one std::mt19937_64 stream with its raw output mapped to [0, 1) by PortableRng
/// (std distributions are implementation-defined); single-threaded, fixed loop order. The same
/// spec gives a bit-identical packing for a given build; across C libraries only std::pow /
/// std::cbrt rounding (radius field, count scaling) could differ in the last bit.
///
/// Units: SI (m).

#include <agedem/engine/ParticleStore.hpp>
#include <agedem/engine/Types.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace agedem::engine {

/// Axis-aligned box lo <= x <= hi.
struct BoxDomain {
    Vec3 lo = Vec3::Zero();  ///< m
    Vec3 hi = Vec3::Ones();  ///< m (each component > lo)
};

/// Cylinder with axis along z: |(x, y) - centre.xy| <= radius, |z - centre.z| <= height / 2.
struct CylinderDomain {
    Vec3 centre = Vec3::Zero();  ///< centroid, m
    double radius = 1.0;         ///< m (> 0)
    double height = 1.0;         ///< m (> 0)
};

/// Half ball: |x - centre| <= radius, with the flat face in the plane z = centre.z and the dome
/// on the +z side (domeUp) or the -z side. The pole (the paper's contact point with the plate
/// for the half-grain) is centre +- radius e_z.
struct HemisphereDomain {
    Vec3 centre = Vec3::Zero();  ///< centre of the flat face, m
    double radius = 1.0;         ///< m (> 0)
    bool domeUp = true;
};

using PackingDomain = std::variant<BoxDomain, CylinderDomain, HemisphereDomain>;

/// Volume of a domain, m^3.
double domainVolume(const PackingDomain& domain);
/// True when point x lies inside the closed domain, shrunk by margin (m, >= 0).
bool domainContains(const PackingDomain& domain, const Vec3& x, double margin = 0.0);
/// Pole of a hemisphere (centre +- radius e_z). Throws ParameterError for other domains.
Vec3 hemispherePole(const HemisphereDomain& h);

/// Nominal particle radius as a function of position, a small closed set of shapes.
///  * Uniform: r(x) = radius.
///  * Radial:  r(x) = nearRadius + (farRadius - nearRadius) t^exponent,
///             t = min(|x - origin| / length, 1)   (grading away from a point).
///  * Planar:  the same with t = min(|(x - origin) . normal| / length, 1)  (away from a plane).
/// Each particle then gets r = r(x) (1 + relativeSpread (2u - 1)), u uniform in [0, 1).
struct RadiusField {
    enum class Kind : std::uint8_t { Uniform, Radial, Planar };
    Kind kind = Kind::Uniform;
    double radius = 1.0;          ///< Uniform: radius, m (> 0)
    double nearRadius = 1.0;      ///< graded: radius at the origin / plane, m (> 0)
    double farRadius = 1.0;       ///< graded: radius at distance >= length, m (> 0)
    Vec3 origin = Vec3::Zero();   ///< graded: the point, or a point of the plane, m
    Vec3 normal = Vec3::UnitZ();  ///< Planar: plane normal (normalised internally)
    double length = 1.0;          ///< graded: grading length, m (> 0)
    double exponent = 1.0;        ///< graded: profile exponent (> 0; 1 = linear)
    double relativeSpread = 0.0;  ///< per-particle uniform spread, in [0, 1)

    static RadiusField uniform(double radius, double relativeSpread = 0.0);
    static RadiusField radial(const Vec3& origin, double nearRadius, double farRadius,
                              double length, double exponent = 1.0, double relativeSpread = 0.0);
    static RadiusField planar(const Vec3& origin, const Vec3& normal, double nearRadius,
                              double farRadius, double length, double exponent = 1.0,
                              double relativeSpread = 0.0);

    /// Nominal radius at x (without the per-particle spread), m.
    double at(const Vec3& x) const;
    /// Smallest and largest nominal radius the field can take (without spread), m.
    double minRadius() const;
    double maxRadius() const;
};

struct PackingSpec {
    PackingDomain domain = BoxDomain{};
    RadiusField radius;
    /// Number of particles. 0 = place particles until their nominal solid volume reaches
    /// (1 - porosity) x domain volume (then the radius field is honoured and the count follows).
    /// > 0 = exactly this many; the nominal radii are first scaled by one factor so that their
    /// solid volume is (1 - porosity) x domain volume.
    std::size_t count = 0;
    /// Expected porosity of the dense packing, in (0, 1). Sets the count or the nominal radius
    /// scale (above). The final porosity is that of the jammed packing, reported in the stats;
    /// ~0.36-0.42 for walled polydisperse packings (walls loosen the first layer).
    double porosity = 0.38;
    std::uint64_t seed = 1;
    /// Bound on the final largest overlap, relative to the smaller radius of the pair (and the
    /// particle radius for a boundary), in (0, 0.1].
    double maxOverlapFraction = 1e-3;
    /// Mean pair overlap / mean radius of the jammed state before the final shrink (the
    /// installed isotropic "stress"), in (0, 0.05]. Larger = faster, more contacts closed.
    double jammedOverlap = 2e-3;
    /// Gap, relative to the smallest particle radius, within which two particles count as a
    /// contact for the coordination statistics (and as bondable), >= 0. PackingStats::
    /// gapTolerance is the absolute value to pass to Simulation::bondNeighbours.
    double contactGapFraction = 0.05;
    /// Relaxation convergence: mean unbalanced force / mean contact force, in (0, 1).
    double forceRatio = 1e-3;
    /// FIRE iteration budget over the whole generation (> 0).
    long maxIterations = 400000;
};

struct PackingStats {
    std::size_t count = 0;
    double domainVolume = 0.0;            ///< m^3
    double porosity = 0.0;                ///< 1 - sum(4/3 pi r^3) / domain volume
    double meanRadius = 0.0;              ///< m
    double minRadius = 0.0;               ///< m
    double maxRadius = 0.0;               ///< m
    double radiusScale = 0.0;             ///< final radius / nominal field radius (common factor)
    double meanOverlapFraction = 0.0;     ///< over overlapping pairs, overlap / min(r1, r2)
    double maxOverlapFraction = 0.0;      ///< max pair overlap / min(r1, r2)
    double maxWallOverlapFraction = 0.0;  ///< max boundary overlap / r
    double gapTolerance = 0.0;            ///< contactGapFraction x minRadius, m
    std::size_t contactPairs = 0;         ///< pairs with gap <= gapTolerance (bondable)
    double meanCoordination = 0.0;        ///< 2 contactPairs / count
    double rattlerFraction = 0.0;         ///< particles with fewer than 3 such contacts
    /// Isotropy of the installed (jammed-state) contact stress sum f d n n^T over pairs:
    /// smallest / largest eigenvalue (1 = isotropic).
    double stressIsotropy = 0.0;
    /// Isotropy of the final contact fabric sum n n^T over bondable pairs (same measure).
    double fabricIsotropy = 0.0;
    double jammedPorosity = 0.0;   ///< porosity before the final shrink
    double finalForceRatio = 0.0;  ///< unbalanced-force ratio of the jammed state
    long iterations = 0;           ///< FIRE iterations
    long neighbourRebuilds = 0;
    bool converged = false;    ///< jammed state reached the force ratio in budget
    double wallSeconds = 0.0;  ///< generation wall time, s
    std::string message;       ///< how it ended, for logs
};

struct PackingResult {
    std::vector<Vec3> positions;  ///< m
    std::vector<double> radii;    ///< m
    PackingStats stats;
};

/// Builds a packing. Throws ParameterError naming the first invalid parameter
/// (e.g. "packing.hemisphere.radius: must be > 0, got -1").
PackingResult generatePacking(const PackingSpec& spec);

/// Appends the packing to a particle store with mass density (kg/m^3, > 0); returns the
/// storage index of the first added particle.
ParticleIndex loadPacking(const PackingResult& packing, ParticleStore& store, double density);

/// Pairs (i < j) whose surface gap is <= gapTolerance (m, >= 0), found with NeighbourGrid:
/// exactly the pairs Simulation::bondNeighbours(material, gapTolerance) should bond.
std::vector<std::pair<std::uint32_t, std::uint32_t>> nearPairs(const std::vector<Vec3>& positions,
                                                               const std::vector<double>& radii,
                                                               double gapTolerance);

/// Order-dependent 64-bit FNV-1a hash of the bit patterns of positions and radii (determinism).
std::uint64_t packingHash(const PackingResult& packing);

}  // namespace agedem::engine
