#pragma once
/// `agedem sweep SWEEP.toml` (docs/calibration.md, "Sweeps"): independent variants of one scene
/// (seeds, resolutions, parameters), each run into its own subdirectory, tabulated in sweep.csv.
///
/// SWEEP.toml:
///
///     schema_version = 1
///     scene = "../quick/bonded-block.toml"   # relative to the sweep file
///     out = "out/sweep-example"              # optional (default out/<sweep file stem>)
///     concurrent = 2                         # optional: runs at once per process (0 = cores)
///     threads_per_run = 1                    # optional (0 = cores / concurrent)
///     [[variant]]                            # explicit variants, in order
///     name = "seed3-beta2-25"
///     set = { "seed" = 3, "corrosion.beta2" = 25.0 }
///     reference = "tight"                    # optional: another variant this one is measured
///                                            # against (sweep.csv: its largest difference)
///     [grid]                                 # cartesian product, after the variants
///     "seed" = [1, 2]
///     "corrosion.beta2" = [15.0, 20.0]
///     checkpoint_interval = 300.0            # optional: s of wall time between checkpoints
///
/// `scene` may name a grain test (scenarios/testD.toml): the overrides then apply to the test
/// file (`components.seed` = 19: both components' microstructure), and each variant is the whole
/// test, both components.
///
/// The library parses, validates and runs; distributing the variants over MPI ranks and
/// printing are app/'s (app/src/SweepCommand.cpp).

#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace agedem::scene {

struct SweepVariant {
    std::string name;  ///< [A-Za-z0-9._-]+, unique: also its output subdirectory
    std::vector<Override> set;
    /// The name of another variant of the sweep that this one is measured against (empty: none),
    /// e.g. the same scene relaxed or clocked more tightly (docs/calibration.md, "Sweeps").
    std::string reference;
};

struct SweepSpec {
    std::filesystem::path file;  ///< the sweep file (messages)
    SceneSource base;            ///< the base scene
    std::filesystem::path outDir;
    int concurrent = 0;     ///< runs at once per process (0 = as many as cores)
    int threadsPerRun = 0;  ///< engine threads per run (0 = cores / concurrent runs)
    std::vector<SweepVariant> variants;
    /// One parsed scene per variant, output.dir = outDir / name: every variant is validated
    /// when the sweep is parsed, before anything runs or is written.
    std::vector<ScenarioSpec> scenes;
    /// Per variant: agedem's version and the scene text after its overrides. A variant whose
    /// OUT/NAME/row.json holds its identity is not run again (docs/calibration.md, "Sweeps").
    std::vector<std::string> identities;
    /// s of wall time between checkpoints of each variant (`checkpoint_interval`; 0 = the
    /// scene's own setting). A variant killed mid-run resumes from OUT/NAME/checkpoint.bin.
    double checkpointInterval = 0.0;
    /// The base is a grain test (a [components] table): one test per variant (the overrides
    /// apply to the test file, e.g. `components.seed`), outputs in OUT/NAME as `agedem run`
    /// writes them for a test; `scenes` is then empty.
    std::vector<GrainTestSpec> tests;
    /// s: the base's exact output times (`output.times`): the table gives each variant's
    /// convergence there (the grain convergence for grain tests), and the summary its spread.
    std::vector<double> times;
    bool onGrainTests() const { return !tests.empty(); }
};

/// Parses and validates a sweep file, and every variant's scene. Throws ScenarioError
/// "FILE: KEY: message" (or "FILE: variant NAME: BASEFILE: KEY: message" for a rejected
/// override). Never writes anything.
SweepSpec parseSweepFile(const std::filesystem::path& file);
SweepSpec parseSweepText(const std::string& text, const std::filesystem::path& file);

/// Moves the sweep's output (`out`) to dir: every variant's output.dir = dir / name.
void setSweepOutDir(SweepSpec& sweep, const std::filesystem::path& dir);

/// A variant's curve against its reference's, over the sample times both runs have (t > 0):
/// the largest |c - c_ref| and the difference at the reference's last sample, both over
/// |c_ref| at that last sample (`agedem compare`'s measure).
struct ReferenceDifference {
    std::string reference;  ///< the reference variant's name (empty: none)
    double largest = std::numeric_limits<double>::quiet_NaN();    ///< -, relative
    double largestAt = std::numeric_limits<double>::quiet_NaN();  ///< s, where it is largest
    double atEnd = std::numeric_limits<double>::quiet_NaN();      ///< -, relative
    std::size_t commonSamples = 0;
};

/// One row of sweep.csv.
struct SweepRow {
    std::size_t index = 0;  ///< variant index in the sweep
    std::string name;
    std::string overrides;  ///< describe(variant.set)
    bool completed = false;
    std::string message;            ///< the clock's message, or the exception that stopped the run
    double finalTime = 0.0;         ///< s
    double finalConvergence = 0.0;  ///< m
    std::size_t failures = 0;       ///< all failures, load application included
    std::size_t loadApplicationFailures = 0;
    std::size_t relaxations = 0;
    long relaxCycles = 0;
    std::size_t particles = 0;
    std::size_t bonds = 0;
    std::uint64_t stateHash = 0;
    double wallSeconds = 0.0;  ///< s, the whole run (build included; a resumed run: since then)
    bool kept = false;         ///< read from the variant's row.json, not run by this call
    /// m: the convergence at each of SweepSpec::times (NaN where the run has no such sample).
    std::vector<double> atTimes;
    /// (s, m): every convergence sample of the run (the grain's for grain tests), in time order.
    std::vector<std::pair<double, double>> samples;
    /// Filled by measureAgainstReferences for a variant with a reference, NaN otherwise.
    ReferenceDifference againstReference;
};

/// Runs variant `index` with `threads` engine threads (0 = the scene's setting), writes its
/// outputs (writeRunOutputs) into its subdirectory and then its row, with its identity, as
/// row.json. A variant whose row.json holds its identity is read instead (kept = true); one
/// with a checkpoint there resumes from it. An exception from the run becomes a row with
/// completed = false and the message, so one bad variant never stops the others. `hooks` reach
/// the run (tests interrupt it).
SweepRow runSweepVariant(const SweepSpec& sweep, std::size_t index, int threads,
                         const RunHooks& hooks = {});

/// Runs `indices` in this process, `concurrent` at a time (>= 1) with `threadsPerRun` engine
/// threads each; rows in the order of `indices`.
std::vector<SweepRow> runSweepVariants(const SweepSpec& sweep,
                                       const std::vector<std::size_t>& indices, int concurrent,
                                       int threadsPerRun);

/// The variants rank `rank` of `ranks` runs: round-robin (index % ranks == rank).
std::vector<std::size_t> variantsOfRank(std::size_t variants, int rank, int ranks);

/// Fills each row's againstReference from the row of its variant's reference (found by name; a
/// reference that did not complete or shares no sample time leaves NaN).
void measureAgainstReferences(const SweepSpec& sweep, std::vector<SweepRow>& rows);

/// sweep.csv: a header and one row per variant, sorted by index. Columns: name, overrides,
/// completed, final_time_s, final_convergence_m, failures, load_application_failures,
/// relaxations, relax_cycles, particles, bonds, state_hash, message, wall_s (last: the only
/// column that differs between two runs of the same sweep).
/// With `times`, one column convergence_at_<t>s_m per time after state_hash. When any row has
/// a reference, the columns reference, largest_difference, largest_difference_at_s,
/// difference_at_end and common_samples follow (relative figures, ReferenceDifference).
std::string sweepTable(std::vector<SweepRow> rows, const std::vector<double>& times = {});

/// sweep_summary.json: over the completed variants, the mean, sample standard deviation, minimum
/// and maximum of the convergence at each time and of the final convergence, with their count
/// (for seed variants of one model: the spread the microstructure causes).
std::string sweepSummary(const SweepSpec& sweep, const std::vector<SweepRow>& rows);

/// One row as a single line (for gathering over MPI) and back. Throws std::invalid_argument
/// for a malformed record.
std::string encodeRow(const SweepRow& row);
SweepRow decodeRow(const std::string& record);

}  // namespace agedem::scene
