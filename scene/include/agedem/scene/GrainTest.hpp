#pragma once
/// A grain test (paper sections 3-4.3): the half-grain for the creep of the grain core and the
/// nominal-contact disk for the maturing of one contact, run as two independent scenes over
/// the same output times, and the grain convergence composed from them (docs/outputs.md,
/// "Grain tests"):
///
///     grain = 2 x (half-grain + one contact)
///
/// (two contacts and two halves of the core between the platens). A test file names the two
/// component scenes and applies its own clock end time and output times to both, so their
/// samples align; it may list the measured grain convergence for the pictures.

#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioRunner.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace agedem::scene {

struct MeasuredPoint {
    double time = 0.0;         ///< s since load application
    double convergence = 0.0;  ///< m, grain convergence (approach of the platens)
};

/// What a test imposes on both components so that their samples align: its [clock] and [output]
/// (unset fields keep the component's own value).
struct GrainTestSettings {
    std::optional<double> endTime;  ///< s
    std::optional<corrosion::ClockKind> kind;
    std::optional<double> firstTime;  ///< s
    std::optional<int> count;
    /// s: exact output times; given (even empty) they replace the components' own
    std::optional<std::vector<double>> times;
    std::optional<bool> paraview;
    std::optional<double> checkpointInterval;  ///< s of wall time
    /// `[components] seed`: both components' scene seed (packings, strengths), instead of
    /// their files' own; a [surface] keeps its own seed.
    std::optional<std::uint64_t> seed;
};

enum class GrainComponent : std::uint8_t { HalfGrain, Contact };

struct GrainTestSpec {
    std::filesystem::path file;
    std::string name;
    std::string test;  ///< the paper's test letter ("A" ... "E"), or empty
    std::filesystem::path halfGrainFile, contactFile;
    /// The components as they run: parsed from their files, then given the test's clock end
    /// time, clock kind (when the test sets one), output times and output directories
    /// (output.dir/halfgrain, output.dir/contact).
    ScenarioSpec halfGrain, contact;
    bool concurrent = true;  ///< run the two components at once (one thread each)
    std::filesystem::path outDir;
    std::vector<MeasuredPoint> measured;
    GrainTestSettings settings;
    std::string text;  ///< the test file's text (kept with the outputs for `agedem resume`)

    const ScenarioSpec& component(GrainComponent which) const {
        return which == GrainComponent::HalfGrain ? halfGrain : contact;
    }
    const std::filesystem::path& componentFile(GrainComponent which) const {
        return which == GrainComponent::HalfGrain ? halfGrainFile : contactFile;
    }
};

/// True when the TOML file at path is a grain test (it has a [components] table). Throws
/// ScenarioError for an unreadable or malformed file.
bool isGrainTestFile(const std::filesystem::path& path);

/// Parses a grain test and both components (paths relative to the test file). Every error is
/// one line naming the file and key; nothing runs or is written.
GrainTestSpec parseGrainTestFile(const std::filesystem::path& path);
GrainTestSpec parseGrainTestText(const std::string& text, const std::filesystem::path& file);

/// One component of the test with dotted-key overrides applied to its scene file, then the
/// test's settings, writing into outDir (the trials of a calibration on grain tests). Throws
/// ScenarioError "CONTEXT: FILE: KEY: message" for a rejected override.
ScenarioSpec grainTestComponent(const GrainTestSpec& test, GrainComponent which,
                                const std::vector<Override>& overrides, const std::string& context,
                                const std::filesystem::path& outDir);

/// One row of the grain convergence (docs/outputs.md, "Grain tests").
struct GrainSample {
    double time = 0.0;       ///< s
    double grain = 0.0;      ///< m, 2 x (halfGrain + contact)
    double halfGrain = 0.0;  ///< m
    double contact = 0.0;    ///< m
    /// Larger of the two components' relative platen force errors.
    double platenForceError = 0.0;
    std::size_t failures = 0;       ///< both components, since load application
    std::size_t contactPoints = 0;  ///< contact disk: particles touching the platen
};

/// The composition: samples of both components at the same times (throws ParameterError when
/// the times differ). With `partial` (a component did not complete) the grain is composed over
/// the times both reached, up to the first that only one has (a failed run's curve ends early,
/// with its last equilibrium at a time of its own).
std::vector<GrainSample> composeGrain(const std::vector<corrosion::ConvergenceSample>& halfGrain,
                                      double halfGrainForce,
                                      const std::vector<corrosion::ConvergenceSample>& contact,
                                      double contactForce, bool partial = false);

struct GrainTestResult {
    RunResult halfGrain, contact;
    std::vector<GrainSample> samples;
    double wallSeconds = 0.0;
};

/// Runs both components (concurrently when spec.concurrent), writes each one's outputs into its
/// directory, composes the grain convergence. hooks apply to both components.
GrainTestResult runGrainTest(const GrainTestSpec& spec, const RunHooks& hooks = {});

/// Continues a grain test whose outputs are in dir (test.toml there): resumes a component that
/// left a checkpoint, reruns one that left neither outputs nor checkpoint, keeps a finished one.
GrainTestResult resumeGrainTest(const std::filesystem::path& dir, GrainTestSpec& spec,
                                const RunHooks& hooks = {});

/// Writes dir/convergence.csv, dir/summary.json, dir/measured.csv and dir/test.toml.
void writeGrainTestOutputs(const GrainTestSpec& spec, const GrainTestResult& result);

/// Reads a component's outputs back (its curve, the failures it lists, the counts and state hash
/// of its summary) for a test composed from its components' outputs.
RunResult readRunOutputs(const std::filesystem::path& dir);

}  // namespace agedem::scene
