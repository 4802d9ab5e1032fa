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
};

struct OutputSpec {
    std::filesystem::path dir = "out";
    double firstTime = 1.0;  ///< first log-spaced output time, s
    int count = 30;          ///< number of log-spaced output times up to end_time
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
    engine::RelaxSettings relax;
    std::optional<corrosion::CorrosionLaw> corrosion;  ///< absent: no time evolution at all
    corrosion::ClockSettings clock;
    OutputSpec output;
    int threads = 0;
};

/// Log-spaced output times from first to end (inclusive), `count` of them (>= 1).
std::vector<double> logSpacedTimes(double first, double end, int count);

}  // namespace agedem::scene
