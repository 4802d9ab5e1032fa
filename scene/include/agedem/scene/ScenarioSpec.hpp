#pragma once
/// What a scene is: plain, typed, validated data parsed from a scenario TOML file.
/// No engine object lives here; ScenarioBuilder turns a spec into a Simulation that contains
/// only the effects the spec lists. Every physical value is SI and documents its unit.

#include <agedem/corrosion/Clock.hpp>
#include <agedem/corrosion/CorrosionLaw.hpp>
#include <agedem/engine/Wall.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace agedem::scene {

/// Thrown for invalid scenario input. what() is one line: "FILE: KEY: message".
class ScenarioError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

enum class Shape : std::uint8_t { Cylinder, Box, Hemisphere };

/// Hertz radius of the nominal contact (paper Eqs. 2-3): a = (3 F R / (4 E*))^(1/3),
/// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2, F the platen force. Defaults: paper Table 4 (sand
/// 70 GPa / 0.17, steel plate 200 GPa / 0.3) and the 0.4 mm grain radius of Table 2.
struct HertzSpec {
    double grainRadius = 0.4e-3;         ///< R, m
    double grainYoungsModulus = 70e9;    ///< E1, Pa
    double grainPoisson = 0.17;          ///< nu1
    double platenYoungsModulus = 200e9;  ///< E2, Pa
    double platenPoisson = 0.3;          ///< nu2
};

/// Hertz contact radius (m) for force F (N) with h (paper Eq. 2).
double hertzContactRadius(const HertzSpec& h, double force);

/// Lateral boundary condition on a cylinder's side (docs/physics.md, "Lateral pressure").
struct LateralSpec {
    double stress = 0.0;      ///< Pa, compression-positive (paper Table 5 sigma_tt)
    double shellDepth = 0.0;  ///< m (0 = two mean particle diameters)
};

struct GeometrySpec {
    Shape shape = Shape::Cylinder;
    double radius = 8e-6;             ///< cylinder / hemisphere radius, m
    double height = 6e-6;             ///< cylinder height, m
    std::vector<double> size;         ///< box edge lengths [x, y, z], m
    std::size_t count = 0;            ///< particles (0 = from porosity)
    double porosity = 0.38;           ///< expected dense-packing porosity
    double particleRadius = 0.36e-6;  ///< nominal radius, m (uniform field)
    double radiusSpread = 0.25;       ///< per-particle relative spread, [0, 1)
    /// Graded field (hemisphere): radius at the pole and far from it (m), grading length (m).
    std::optional<double> radiusNear, radiusFar, gradingLength;
    double density = 2650.0;  ///< kg/m^3
    /// Set when the radius came from [hertz] (paper Eq. 2) instead of geometry.radius.
    std::optional<HertzSpec> hertz;
    /// Packing cache directory ("" = $AGEDEM_PACKING_CACHE, unset = none); engine/PackingCache.
    std::string packingCache;
};

struct BondSpec {
    double youngsModulus = 70e9;     ///< E_bar, Pa
    double stiffnessRatio = 2.5;     ///< kn_bar / ks_bar
    double radiusMultiplier = 1.0;   ///< lambda
    double tensileStrength = 10e9;   ///< mean sigma_c, Pa
    double tensileStrengthSd = 0.0;  ///< Pa
    double shearStrength = 10e9;     ///< mean tau_c, Pa
    double shearStrengthSd = 0.0;    ///< Pa
};

struct ContactSpec {
    double youngsModulus = 70e9;  ///< Pa
    double stiffnessRatio = 2.5;
    double friction = 0.5;
};

struct SurfaceSpec {
    double rms = 621e-9;  ///< RMS height of the periodic field, m
    double hurst = 0.8;
    double rollOff = 0.5e6;    ///< q_r, 1/m
    double shortCutoff = 0.0;  ///< q_s, 1/m (0 = grid Nyquist)
    int grid = 256;
    std::uint64_t seed = 1;
    bool wholeParticleRule = false;  ///< carve rule: false = centre below the surface (default)
    /// Depth of the surface's mean plane below the top of the uncarved disk, m (> 0).
    double datumDepth = 1.5e-6;
};

struct PlatenSpec {
    double force = 0.1;  ///< target compressive force, N
    engine::ServoMode mode = engine::ServoMode::Dynamic;
    double gain = 0.5;               ///< PFC gain factor (mode = pfc)
    double maxSpeedFraction = 1e-4;  ///< speed cap, x mean particle radius per relaxation step
    double tolerance = 1e-3;         ///< relative force error accepted at equilibrium
    /// Platen-particle friction coefficient (absent: the [contacts] value).
    std::optional<double> friction;
};

/// The fixed base wall under the particles (the hemisphere's flat face: the grain's symmetry
/// plane; the disk's underside: the grain below the contact region).
struct BaseSpec {
    /// Base-particle friction coefficient (absent: 0 for a hemisphere, whose flat face is a
    /// symmetry plane without tangential restraint; the [contacts] value otherwise).
    std::optional<double> friction;
};

struct OutputSpec {
    std::filesystem::path dir = "out";
    double firstTime = 1.0;  ///< first log-spaced output time, s
    int count = 30;          ///< number of log-spaced output times up to end_time
    /// Exact output times besides the log-spaced ones, s (the paper's 1, 5, 20 and 25 days).
    std::vector<double> times;
    /// Write ParaView files (docs/outputs.md) at t = 0, at each exact time and at the end.
    bool paraview = false;
    /// s of wall time between checkpoints (docs/checkpoints.md); 0 = no checkpoints.
    double checkpointInterval = 0.0;
};

struct ScenarioSpec {
    std::filesystem::path file;  ///< where the spec came from (for messages)
    std::string name;
    std::uint64_t seed = 1;
    GeometrySpec geometry;
    BondSpec bonds;
    /// Absent: no particle-particle contacts. The base and the platen always touch the
    /// particles, with these values or, without [contacts], the defaults.
    std::optional<ContactSpec> contacts;
    std::optional<SurfaceSpec> surface;  ///< absent: flat top, no carving, no FFT
    PlatenSpec platen;
    BaseSpec base;
    std::optional<LateralSpec> lateral;  ///< absent: the side is free
    engine::RelaxSettings relax;
    /// [relax] damping: how damped relaxation removes kinetic energy ("local", "fire" or
    /// "adaptive-viscous").
    engine::Damping damping = engine::Damping::Local;
    std::optional<corrosion::CorrosionLaw> corrosion;  ///< absent: no time evolution at all
    corrosion::ClockSettings clock;
    OutputSpec output;
    int threads = 0;
};

/// Log-spaced output times from first to end (inclusive), `count` of them (>= 1).
std::vector<double> logSpacedTimes(double first, double end, int count);

}  // namespace agedem::scene
