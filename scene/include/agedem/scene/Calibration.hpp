#pragma once
/// `agedem calibrate CALIBRATION.toml` (docs/calibration.md): fits scene parameters to a
/// measured convergence curve.
///
/// * beta1 costs no runs. Mechanics is quasi-static and rate-independent, so a run with beta1
///   is the run at beta1_ref on the time axis t beta1_ref / beta1 (docs/calibration.md, "The
///   time-scale identity"; tests/corrosion/TimeScaleTest.cpp): c(t; beta1) = c_ref(t beta1 /
///   beta1_ref). One run per trial of the other parameters covers every beta1 in the bounds; the
///   fit over beta1 is a 1-D search over the shift in log time on the interpolated curve.
/// * The other parameters (dotted scene keys: "corrosion.beta2", "corrosion.activation_stress",
///   ...) are fitted by NLopt (BOBYQA by default, or Nelder-Mead) on the beta1-minimised
///   objective, with the seed (packing, strengths) held fixed during one fit.
/// * One fit per seed; the mean over seeds is the estimate and the sample standard deviation
///   over seeds its uncertainty (the spread the microstructure alone causes).
///
/// CALIBRATION.toml:
///
///     schema_version = 1
///     scene = "../quick/bonded-block.toml"   # relative to this file
///     out = "out/calibration-example"        # optional (default out/<file stem>)
///     seeds = [1, 2, 3]                      # one fit each (default: each scene's own seed)
///     # or seed_offsets = [0, 1]: one fit each, every scene at its own seed + the offset
///     samples_per_decade = 10                # output density of the fit runs (default 10)
///     stop_factor = 3.0                      # stop a trial past this x max |measured| (0 = never)
///     concurrent = 0                         # fits at once per process (0 = cores)
///     threads_per_run = 0                    # engine threads per run (0 = cores / concurrent)
///     set = { "clock.eps" = 0.1 }            # optional overrides of every run
///     [measured]                             # the measured curve, in this file
///     time_s = [86400.0, 432000.0, 1728000.0]
///     convergence_m = [2.1e-8, 3.0e-8, 4.2e-8]
///     [beta1]                                # fitted by the time shift (omit: not fitted)
///     min = 1e-12                            # m/s
///     max = 1e-8                             # m/s
///     reference = 1e-10                      # beta1_ref of the runs (default sqrt(min max))
///     [[parameter]]                          # fitted by the optimiser
///     key = "corrosion.beta2"
///     min = 10.0
///     max = 40.0
///     log = false                            # search log(value) instead (bounds > 0)
///     start = 20.0                           # default: the middle of the (log) range
///     tied = { "bonds.shear_strength" = 1.0 } # optional: keys set to factor x the value
///     [optimizer]
///     method = "bobyqa"                      # or "nelder-mead", or "grid" (every parameter
///                                            # then lists `values = [...]`, all tried)
///     max_evaluations = 40                   # per seed
///     tolerance = 1e-3                       # on the parameters, fraction of each range
///
/// On grain tests instead of one scene (docs/calibration.md, "Fitting on grain tests"): `tests`
/// replaces `scene` and `[measured]`; the parameters apply to one component of every test, the
/// other component runs once (its parameters are not fitted) and each trial scores
/// grain = 2 x (half-grain + contact) against every test's [measured] grain convergence:
///
///     tests = ["../../testB.toml", "../../testE.toml"]   # relative to this file
///     component = "contact"                  # the fitted component ("contact" or "halfgrain")
///     [beta1]                                # optional: the fitted component's beta1, one
///     min = 3e-15                            # value for every test, by the time shift of one
///     max = 1e-12                            # run per test at `reference` (then no `set` of
///     reference = 1e-12                      # corrosion.beta1); absent: each scene's own
///     predict = ["../../testA.toml"]         # beta1 only: tests read at the fitted beta1
///                                            # (docs/calibration.md, "Predictions")

#include <agedem/corrosion/Clock.hpp>
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/KeptRuns.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace agedem::scene {

/// Grid: every combination of the parameters' `values` is run (the cartesian product), for a
/// parameter the curves are known to be rough or flat in, where a local optimiser wanders.
enum class OptimizerMethod : std::uint8_t { Bobyqa, NelderMead, Grid };

struct CalibrationParameter {
    std::string key;  ///< dotted scene key (never corrosion.beta1: [beta1] fits it)
    double min = 0.0, max = 0.0;
    bool logScale = false;
    std::optional<double> start;
    /// Keys that follow the parameter: each is set to factor x its value (a contact strength
    /// fitted as one number for the tensile and shear means and their spreads).
    std::vector<std::pair<std::string, double>> tied;
    /// OptimizerMethod::Grid only: the values tried, each in [min, max] (required then).
    std::vector<double> values;
};

/// A convergence curve: time_s ascending, > 0; convergence in m.
struct Curve {
    std::vector<double> time;         ///< s
    std::vector<double> convergence;  ///< m
};

/// A grain test a calibration on tests is scored on.
struct CalibrationTarget {
    std::string name;    ///< the test letter, or its name
    GrainTestSpec test;  ///< parsed, with both components
    Curve measured;      ///< the test's measured grain convergence (m)
};

struct CalibrationSpec {
    std::filesystem::path file;
    SceneSource base;  ///< the scene (one-scene mode; empty on tests)
    std::filesystem::path outDir;
    Curve measured;  ///< one-scene mode
    /// Calibration on grain tests: the fitted component of each, scored as grain = 2 x
    /// (half-grain + contact) against the test's measured curve. Empty: one scene.
    std::vector<CalibrationTarget> targets;
    /// Grain tests predicted, not fitted (`predict`; a beta1-only calibration on tests): the
    /// fitted component of each runs at beta1Reference like a target's, and its grain curve is
    /// read at each seed's fitted beta1 by the time shift at the test's output times (held in
    /// `measured.time`; `measured.convergence` stays empty). docs/calibration.md, "Predictions".
    std::vector<CalibrationTarget> predictions;
    GrainComponent fittedComponent = GrainComponent::Contact;
    bool beta1Fitted = false;               ///< a [beta1] table: fitted by the time shift
    double beta1Min = 0.0, beta1Max = 0.0;  ///< m/s (both the scene's beta1 when not fitted)
    double beta1Reference = 0.0;            ///< m/s: the beta1 every run uses
    std::vector<CalibrationParameter> parameters;
    std::vector<Override> set;         ///< applied to every run
    std::vector<std::uint64_t> seeds;  ///< one fit each
    /// No `seeds` in the file: one fit, every run with its scene's own seed (on tests, each
    /// test keeps its packing; seeds holds the first scene's seed as the fit's label). With
    /// `seed_offsets` instead, one fit per offset, each scene at its own seed + the offset
    /// (offset 0 is the scenes as they are, the same runs as without either key); the fits are
    /// labelled seedLabelBase + offset, seedLabelBase being the first scene's seed.
    bool scenesKeepTheirSeeds = false;
    std::uint64_t seedLabelBase = 0;
    OptimizerMethod method = OptimizerMethod::Bobyqa;
    int maxEvaluations = 40;  ///< runs per seed (>= 1)
    double tolerance = 1e-3;  ///< parameter tolerance, fraction of each (log) range
    int samplesPerDecade = 10;
    /// A trial stops once its convergence passes stopFactor x max |measured| (0 = never):
    /// the rest of its run could not improve the fit (docs/calibration.md, "Stopping a trial").
    double stopFactor = 3.0;
    int concurrent = 0;
    int threadsPerRun = 0;
    /// Runs are kept in outDir/runs and reused (KeptRuns.hpp; `keep_runs`, default true).
    bool keepRuns = true;
    /// Where the runs are kept (`runs`, relative to the working directory like `out`; default
    /// outDir/runs). Calibrations that share a store share their runs: a run is named by its
    /// identity, so another calibration's half-grain or trial is read, not run again.
    std::filesystem::path runsDir;
    /// s of wall time between the checkpoints of a kept run (`checkpoint_interval`; 0 = none).
    double checkpointInterval = 300.0;
    /// The store the runs of this calibration go through (empty when !keepRuns).
    KeptRuns keptRuns() const;
    /// The scene of one run: the overrides (set, seed, parameters) plus the fit-run clock: beta1
    /// = beta1Reference and output times covering [t_min beta1Min, t_max beta1Max] /
    /// beta1Reference at samplesPerDecade. Throws ScenarioError for a rejected value.
    ScenarioSpec trialScene(std::uint64_t seed, const std::vector<double>& values) const;
    /// On tests: the fitted component of target k for one trial (seed, parameters, a stop past
    /// stopFactor x max |measured| of the grain), at the test's own times, writing nothing.
    ScenarioSpec trialComponent(std::size_t k, std::uint64_t seed,
                                const std::vector<double>& values) const;
    /// On tests: the other component of target k as it runs once for the whole calibration.
    const ScenarioSpec& fixedComponent(std::size_t k) const;
    /// The identities of those runs (KeptRuns.hpp): the scene text after every override, the
    /// settings a grain test adds, and agedem's version. Equal identities, equal runs.
    std::string trialSceneIdentity(std::uint64_t seed, const std::vector<double>& values) const;
    std::string trialComponentIdentity(std::size_t k, std::uint64_t seed,
                                       const std::vector<double>& values) const;
    std::string fixedComponentIdentity(std::size_t k) const;
    /// Run k of a trial, whatever the calibration scores: on tests trialComponent(k, ...),
    /// otherwise trialScene (k = 0); and its identity.
    ScenarioSpec trialRun(std::size_t k, std::uint64_t seed,
                          const std::vector<double>& values) const;
    std::string trialRunIdentity(std::size_t k, std::uint64_t seed,
                                 const std::vector<double>& values) const;
    bool onTests() const { return !targets.empty(); }
    /// Every trial run is known before the first starts (a grid, or beta1 only): plannedRuns.
    bool plansRuns() const { return parameters.empty() || method == OptimizerMethod::Grid; }
    /// Fits beta1 by the time shift over a range, on planned runs (beta1 only, or beta1 at each
    /// point of a grid): one run per curve and point serves every beta1, so runs can be scored
    /// part-way or up to a failure (provisionalFits, "When a model fails"). An optimiser's
    /// failed trial scores kFailedRunObjective instead: its next trial is chosen from it.
    bool readsRunsPartWay() const { return beta1Fitted && beta1Min < beta1Max && plansRuns(); }
    /// s: the latest time the fit reads of run target k (a test's last measured or output
    /// time, a prediction's last output time; on one scene, its last measured time), before
    /// the time shift.
    double lastReadTime(std::size_t k) const;
    /// The tests that have runs: the targets, then the predictions (index k of the component
    /// functions above runs over both).
    std::size_t runTargetCount() const { return targets.size() + predictions.size(); }
    const CalibrationTarget& runTarget(std::size_t k) const {
        return k < targets.size() ? targets.at(k) : predictions.at(k - targets.size());
    }
    bool isPrediction(std::size_t k) const { return k >= targets.size(); }
};

/// On tests: the curve of every target's fixed component (run once, shared by every trial and
/// seed). Targets whose fixed component is the same scene at the same times share one run.
struct FixedCurves {
    /// Per target, then per prediction (CalibrationSpec::runTarget order).
    std::vector<std::vector<corrosion::ConvergenceSample>> samples;
    double wallSeconds = 0.0;
};

/// Runs the distinct fixed components one after another (`threads` engine threads each, so a
/// rank's cores all work on the one running) and, when outDir is not empty, writes each one's
/// outputs into outDir/fixed-NAME. Throws ScenarioError when one does not complete (nothing to
/// score against). One-scene calibrations get an empty result. A component found in `kept` is not
/// run again (its outputs are then not rewritten); one that runs is kept, and with an enabled store
/// it checkpoints there like a trial and a killed one resumes (hooks reach the run).
FixedCurves runFixedComponents(const CalibrationSpec& spec, int threads,
                               const std::filesystem::path& outDir,
                               const KeptRuns& kept = KeptRuns{}, const RunHooks& hooks = {});

/// Parses and validates the file, including a trial scene at the bounds and starts of every
/// parameter (so a bad key fails before any run). Throws ScenarioError "FILE: KEY: message".
CalibrationSpec parseCalibrationFile(const std::filesystem::path& file);
CalibrationSpec parseCalibrationText(const std::string& text, const std::filesystem::path& file);

/// c(t) from a run's samples (the t = 0 sample first): linear in t up to the first output time,
/// linear in log t after it (the output times are log spaced), the last value beyond the end.
double interpolateCurve(const std::vector<corrosion::ConvergenceSample>& samples, double t);

/// The objective: RMS over the measured points of (model - measured), over max |measured|
/// (dimensionless; 0 = a perfect fit). On tests, the RMS of the tests' objectives.
double curveObjective(const std::vector<corrosion::ConvergenceSample>& samples, double timeScale,
                      const Curve& measured);

struct Beta1Fit {
    double beta1 = 0.0;  ///< m/s
    double objective = 0.0;
};

/// The best beta1 in [min, max] for a curve computed at beta1Reference: a scan in log beta1
/// followed by golden-section refinement (the objective is a function of one variable, cheap,
/// but not unimodal when failures make steps in the curve).
Beta1Fit fitBeta1(const std::vector<corrosion::ConvergenceSample>& samples,
                  const CalibrationSpec& spec);

/// The same search on any objective of the time scale beta1 / beta1Reference (on grain tests:
/// the RMS of the tests' objectives, every fitted component read on the shifted axis). Without
/// a fitted beta1 (or min = max): the objective at that one value.
Beta1Fit minimiseOverBeta1(const std::function<double(double)>& objectiveOfTimeScale,
                           const CalibrationSpec& spec);

/// One run of the optimiser (evaluations.csv).
struct Evaluation {
    std::uint64_t seed = 0;
    int index = 0;               ///< 0-based within the seed's fit
    std::vector<double> values;  ///< the parameters (scene units), in spec order
    double beta1 = 0.0;          ///< the best beta1 for this run, m/s
    double objective = 0.0;
    bool completed = false;  ///< the run reached its end time
    double wallSeconds = 0.0;
    std::string message;
};

/// The best run against one measured curve (the scene, or one grain test).
struct TargetFit {
    std::string name;        ///< "scene", or the test's name
    double objective = 0.0;  ///< this curve's part of the objective
    Curve fitted;            ///< the best run on the fitted beta1's time axis (grain on tests)
    std::vector<double> residuals;  ///< model - measured at the measured times, m
};

/// A predicted test at one seed's fitted beta1: its grain convergence at the test's output
/// times, read from its run at beta1Reference by the time shift.
struct TargetPrediction {
    std::string name;
    std::vector<double> time;   ///< s
    std::vector<double> grain;  ///< m: 2 x (half-grain + contact)
    /// Its run completed; else `grain` holds the measured times (a prefix) that the run
    /// reached at this beta1 before it failed, and `message` says why it failed.
    bool completed = false;
    std::string message;
};

struct SeedFit {
    std::uint64_t seed = 0;
    std::vector<double> values;  ///< fitted parameters, spec order
    double beta1 = 0.0;          ///< fitted (or fixed) beta1, m/s
    double objective = 0.0;
    std::string result;  ///< the optimiser's stop reason
    std::vector<Evaluation> evaluations;
    std::vector<TargetFit> targets;             ///< one per measured curve (one on a scene)
    std::vector<TargetPrediction> predictions;  ///< one per spec.predictions
};

/// Fits one seed (runs are sequential; `threads` engine threads each, 0 = the scene's).
/// A run that throws or does not complete scores kFailedRunObjective. On tests, `fixed` holds
/// runFixedComponents' curves.
/// Every run goes through `kept` (KeptRuns.hpp): a run kept by an earlier call, another rank
/// or a killed calibration is read, not run again.
SeedFit fitSeed(const CalibrationSpec& spec, std::uint64_t seed, int threads,
                const FixedCurves& fixed = {}, const KeptRuns& kept = KeptRuns{});

/// One trial run of a grid calibration, or of one that fits beta1 only (the fitted component of
/// one test, or the scene), known before any run: such runs are independent, so they are
/// spread over ranks and cores first and kept, and the fit then reads them.
struct PlannedRun {
    std::string label;     ///< "test E, seed 9, bonds.tensile_strength = 5e+09"
    std::string identity;  ///< KeptRuns identity
    ScenarioSpec scene;
    /// Where the run's full outputs go when it runs to its end (a fixed component's
    /// OUT/fixed-NAME); empty: only its curve is kept (a trial).
    std::filesystem::path outputs;
    /// s: the latest time of its test or scene that a fit by the time shift reads from this
    /// run, at beta1 = beta1Reference (CalibrationSpec::lastReadTime); 0 for a fixed component.
    /// At beta1 = b the fit reads the run up to lastReadTime b / beta1Reference.
    double lastReadTime = 0.0;
};

/// s: where run p must pause so that a fit by the time shift can read it for every beta1 up to
/// cover (m/s): lastReadTime x cover / beta1Reference; 0 (no pause) for a fixed component or
/// when cover reaches the bounds' top, whose runs go to their end anyway (docs/calibration.md,
/// "Covering a beta1").
double pauseToCover(const CalibrationSpec& spec, const PlannedRun& p, double cover);

/// The distinct fixed components of a calibration on tests (targets whose fixed component is
/// the same run share one, as in the store), in target order, labelled "fixed half-grain of
/// test B", their outputs in outDir/fixed-NAME (none when outDir is empty). Empty for a
/// one-scene calibration. They depend on nothing, so they share the cores with the trials.
std::vector<PlannedRun> fixedComponentRuns(const CalibrationSpec& spec,
                                           const std::filesystem::path& outDir);

/// Runs one planned run through the store (kept: read, checkpointed: resumed, else run and
/// kept; without a store it just runs), writing its outputs when it ran to its end and
/// `outputs` is set.
KeptRun runPlanned(const PlannedRun& run, const KeptRuns& kept, const RunHooks& hooks = {});

/// Every trial run of a grid calibration, test by test in the file's order (list the cheap
/// tests first: they finish first), then seed by seed, then grid point by grid point in the
/// order of the parameters' `values` (beta1 only: one point per seed). Empty for an optimiser
/// (its runs depend on each other).
std::vector<PlannedRun> plannedRuns(const CalibrationSpec& spec);

/// "key = value, key = value" for a grid point's values (empty without parameters).
std::string gridPointLabel(const CalibrationSpec& spec, const std::vector<double>& values);

/// One run of a calibration and where it stands in the calibration's store.
struct CalibrationRunStatus {
    std::string label;             ///< "test C, seed 6", "fixed half-grain of test B"
    double stopConvergence = 0.0;  ///< m: the run ends there too (0 = only at its end time)
    KeptRunStatus status;
};

/// The fixed components (each distinct run once) and then plannedRuns(spec), each with its
/// status in spec.keptRuns(), running nothing (`agedem calibrate --status`). An optimiser's
/// runs are not planned up front: only the fixed components are listed for it.
std::vector<CalibrationRunStatus> calibrationStatus(const CalibrationSpec& spec);

/// One measured point in a provisional fit: the beta1 range its run covers on its own (wider
/// than its curve's for the earlier points) and how close the model comes to it there.
struct ProvisionalPoint {
    double time = 0.0;          ///< s, the measured time
    double measured = 0.0;      ///< m
    double coveredBeta1 = 0.0;  ///< m/s: beta1Reference x reachedTime / time, at most beta1Max
    /// The beta1 in [beta1Min, min(beta1Max, coveredBeta1)] whose model comes closest to this
    /// point, and model - measured there (m; on tests the grain's), when that range is not
    /// empty. A large miss over the whole bounds means no beta1 in them fits this point.
    std::optional<double> closestBeta1;
    double missAtClosest = 0.0;
    /// m: the model (on tests the grain's) at this time at the joint fit's beta1, when there is
    /// a joint fit (its range is covered by every curve, so by this point too).
    std::optional<double> modelAtJoint;
    /// m: the model at the beta1 asked of provisionalFits, when this point's run covers it.
    std::optional<double> modelAtAsked;
    /// The fitted component's state where modelAtJoint reads it (the last output sample at or
    /// before that time of its run): contact points on the platen (the paper's Fig. 11) and
    /// bonds broken since t = 0.
    std::optional<std::size_t> contactsAtJoint, failuresAtJoint;
    /// s on the measured time axis: where that sample lies at the joint best (at or before
    /// `time`; the runs' output samples are log-spaced, so two nearby days can share one).
    double stateTime = 0.0;
    /// Those failures by cause, indexed by engine::FailureCause (the paper's Fig. 12).
    std::optional<std::array<std::size_t, engine::kFailureCauseCount>> failuresByCauseAtJoint;
};

/// One measured curve in a provisional fit.
struct ProvisionalTarget {
    std::string name;  ///< "scene", or the test's name
    /// s on the fit run's clock: the last output sample of its run so far (its end time once
    /// completed; 0 when it has not started).
    double reachedTime = 0.0;
    /// Why the run failed at reachedTime (empty while it runs or once it has completed): its
    /// samples up to there are still equilibria, so a prediction reads them.
    std::string endedBecause;
    /// Contact points on the platen at the t = 0 equilibrium of the fitted component's run.
    std::optional<std::size_t> contactsAtStart;
    /// m/s: every measured time of this curve maps onto the run's samples so far for beta1 up
    /// to this (beta1Max once the run has completed; 0 before its first sample).
    double coveredBeta1 = 0.0;
    /// This curve's own best beta1 over [beta1Min, min(beta1Max, coveredBeta1)], when that
    /// range is not empty.
    std::optional<Beta1Fit> alone;
    /// The best lies at the upper end of a range that the run has not finished: a larger beta1
    /// may fit better once the run reaches further.
    bool aloneAtCoverageEdge = false;
    std::vector<ProvisionalPoint> points;  ///< in the measured order
    /// A fitted test's own output times that are not measured (the paper's day 25), read at the
    /// joint best where its run reaches (`measured` NaN, no closest beta1): the grain and the
    /// fitted component's contact points and failures by cause there.
    std::vector<ProvisionalPoint> unmeasured;
};

/// What the runs kept so far already say about a calibration that fits beta1 by the time shift
/// on planned runs (beta1 only, or at each point of a grid): by the time-scale identity a
/// reference run that has reached t_run scores every beta1 up to beta1Reference t_run /
/// t_measured exactly as its completed run will (docs/calibration.md, "Provisional fits").
struct ProvisionalFit {
    std::uint64_t seed = 0;
    /// The grid point, in the order of the parameters (empty when beta1 is the only one).
    std::vector<double> values;
    std::vector<ProvisionalTarget> targets;  ///< one per measured curve
    double coveredBeta1 = 0.0;               ///< m/s: the smallest of the targets' (0: none)
    /// The calibration's own objective (every curve) over [beta1Min, min(beta1Max,
    /// coveredBeta1)]: the final fit when every run has completed.
    std::optional<Beta1Fit> joint;
    bool jointAtCoverageEdge = false;
    /// coveredBeta1 is set by a run that failed (ProvisionalTarget::endedBecause): it will not
    /// grow, and a beta1 above it would ask that model for days past its failure.
    bool coverageEndedByFailure = false;
    /// Why nothing can be scored for this seed yet (a fixed component that has not completed,
    /// a trial that failed), or empty.
    std::string unavailable;
    /// One per spec.predictions: `points` at the test's output times (no measurement), each with
    /// the beta1 its run covers there and the grain at the joint best and the asked beta1
    /// where covered.
    std::vector<ProvisionalTarget> predictions;
};

/// One provisional fit per seed and grid point (seed by seed, the points in plannedRuns'
/// order; one point without [[parameter]]) from the runs in spec's store, running nothing; with
/// askedBeta1 (m/s, within the bounds) each covered point also gets the model there (to read
/// a curve that is not fitted at the beta1 the others fit). Throws ScenarioError naming the
/// file when the calibration's runs are not planned up front (an optimiser) or it does not fit
/// beta1, or when askedBeta1 lies outside the bounds.
std::vector<ProvisionalFit> provisionalFits(const CalibrationSpec& spec,
                                            std::optional<double> askedBeta1 = std::nullopt);

/// The readings of provisional fits as JSON: per seed and grid point (its values under
/// `grid_point`) the joint best beta1 and, per fitted and predicted test, the contact points at
/// the start and, at every measured and output day, the grain and the fitted component's
/// contact points and failures by cause at the joint best (the paper's Figs. 11 and 12 counts).
/// What `agedem calibrate` writes to `figures.json` once a calibration on tests that reads its
/// runs part-way has completed, where each point's joint best is its fit.
std::string provisionalFitsJson(const CalibrationSpec& spec,
                                const std::vector<ProvisionalFit>& fits);

/// The objective of a run that failed: worse than any completed run can score against data
/// that is not all zero.
inline constexpr double kFailedRunObjective = 10.0;

/// The estimate over seeds.
struct CalibrationResult {
    std::vector<SeedFit> fits;  ///< in spec.seeds order
    /// Per spec.predictions, per output time: mean and sample standard deviation over the seeds
    /// whose prediction run completed (m; spread 0 with one seed; mean NaN with none).
    std::vector<std::vector<double>> predictionMean, predictionSpread;
    /// Per parameter (spec order), then beta1 last when fitted: mean and sample standard
    /// deviation over seeds (0 with one seed), in log10 for log-scale parameters and beta1.
    std::vector<std::string> names;
    std::vector<bool> log10;
    std::vector<double> mean, spread;
    /// A grid with parameters: the per-seed picks above may lie at different grid points, and
    /// their mean is then no point of the grid. This is the one point whose objective, averaged
    /// over the seeds, is lowest among the points every seed completed: one consistent set of
    /// constants, with each seed's best beta1 there (docs/calibration.md, "The uncertainty").
    struct GridPoint {
        std::vector<double> values;  ///< the parameters, spec order
        double meanObjective = 0.0;
        std::vector<double> beta1;  ///< per seed (spec.seeds order), m/s
        double beta1MeanLog10 = 0.0, beta1SpreadLog10 = 0.0;
    };
    std::optional<GridPoint> gridJoint;
};

CalibrationResult summarizeCalibration(const CalibrationSpec& spec, std::vector<SeedFit> fits);

/// calibration.json (estimate, spread, per-seed fits, residuals), evaluations.csv (the
/// objective at every evaluation), measured.csv and fitted_curves.dat (gnuplot blocks, one per
/// seed) into dir (created), each written atomically.
void writeCalibrationOutputs(const CalibrationSpec& spec, const CalibrationResult& result,
                             const std::filesystem::path& dir);

/// A fit as one line (for gathering over MPI) and back; std::invalid_argument when malformed.
std::string encodeSeedFit(const SeedFit& fit);
SeedFit decodeSeedFit(const std::string& record);

}  // namespace agedem::scene
