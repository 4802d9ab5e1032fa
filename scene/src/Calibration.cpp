// `agedem calibrate` (Calibration.hpp; docs/calibration.md): beta1 by the time shift of one run,
// the other parameters by NLopt, one fit per seed, the spread over seeds as the uncertainty.
#include "CartesianProduct.hpp"
#include "InputFile.hpp"
#include "Log.hpp"
#include "SummaryJson.hpp"

#include <agedem/scene/Calibration.hpp>
#include <agedem/scene/KeptRuns.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <nlopt.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

namespace agedem::scene {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kCalibrationSchemaVersion = 1;
/// Keys the fit runs own: the seed and beta1 (the fit sets them), the clock's span and the
/// output times (chosen to cover every beta1 in the bounds) and the output directory.
/// On tests, the test sets the clock's span and the output times of both components.
const std::set<std::string> kOwnedKeys = {
    "seed",       "corrosion.beta1",   "clock.end_time", "clock.stop_convergence",
    "output.dir", "output.first_time", "output.count",   "output.times"};

/// Points of the beta1 scan in log beta1 before refinement: fine enough that a step of the
/// curve (a failure) spans several points over the shift range of a few decades.
constexpr int kBeta1ScanPoints = 401;
constexpr int kGoldenIterations = 60;

double toUnit(const CalibrationParameter& p, double v) {
    return p.logScale ? (std::log(v) - std::log(p.min)) / (std::log(p.max) - std::log(p.min))
                      : (v - p.min) / (p.max - p.min);
}

double fromUnit(const CalibrationParameter& p, double x) {
    x = std::clamp(x, 0.0, 1.0);
    return p.logScale ? std::exp(std::log(p.min) + x * (std::log(p.max) - std::log(p.min)))
                      : p.min + x * (p.max - p.min);
}

std::string resultText(nlopt_result r) {
    switch (r) {
        case NLOPT_SUCCESS:
            return "success";
        case NLOPT_STOPVAL_REACHED:
            return "objective reached 0";
        case NLOPT_FTOL_REACHED:
            return "objective tolerance reached";
        case NLOPT_XTOL_REACHED:
            return "parameter tolerance reached";
        case NLOPT_MAXEVAL_REACHED:
            return "evaluation budget used";
        case NLOPT_MAXTIME_REACHED:
            return "time budget used";
        case NLOPT_FAILURE:
            return "NLopt failure";
        case NLOPT_INVALID_ARGS:
            return "NLopt: invalid arguments";
        case NLOPT_OUT_OF_MEMORY:
            return "NLopt: out of memory";
        case NLOPT_ROUNDOFF_LIMITED:
            return "round-off limited";
        case NLOPT_FORCED_STOP:
            return "stopped";
        default:
            return "NLopt result " + std::to_string(static_cast<int>(r));
    }
}

void checkCurve(detail::Keys& r, const Curve& c) {
    if (c.time.empty()) r.fail("time_s", "missing (the measured times, s)");
    if (c.time.size() != c.convergence.size())
        r.fail("convergence_m", "must have as many values as time_s (" +
                                    std::to_string(c.time.size()) + "), got " +
                                    std::to_string(c.convergence.size()));
    for (std::size_t k = 0; k < c.time.size(); ++k) {
        if (!(c.time[k] > 0.0)) r.fail("time_s", "every time must be > 0 s");
        if (k > 0 && !(c.time[k] > c.time[k - 1])) r.fail("time_s", "must be strictly increasing");
    }
    if (std::all_of(c.convergence.begin(), c.convergence.end(), [](double v) { return v == 0.0; }))
        r.fail("convergence_m", "must not be all zero (the objective is relative to its maximum)");
}

}  // namespace

namespace {

/// The overrides of one trial: every run's `set`, the seed, the parameters and their tied keys.
/// `ownSeed` is the seed of the scene the trial runs (for `seed_offsets`).
std::vector<Override> trialOverrides(const CalibrationSpec& spec, std::uint64_t seed,
                                     const std::vector<double>& values, std::uint64_t ownSeed) {
    std::vector<Override> o = spec.set;
    if (!spec.scenesKeepTheirSeeds)
        o.push_back({"seed", static_cast<std::int64_t>(seed)});
    else if (seed != spec.seedLabelBase)  // offset 0 leaves the scene as it is
        o.push_back({"seed", static_cast<std::int64_t>(ownSeed + (seed - spec.seedLabelBase))});
    for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
        o.push_back({spec.parameters[k].key, values.at(k)});
        for (const auto& [key, factor] : spec.parameters[k].tied)
            o.push_back({key, factor * values.at(k)});
    }
    return o;
}

double peakOf(const Curve& c) {
    double peak = 0.0;
    for (double v : c.convergence) peak = std::max(peak, std::abs(v));
    return peak;
}

}  // namespace

namespace {

/// The clock of a run at beta1Reference that covers every measured time for every beta1 in the
/// bounds: c(t; beta1) = c_ref(t beta1 / beta1Reference).
struct FitRunClock {
    double end = 0.0, first = 0.0;  ///< s
    std::int64_t count = 2;
};

FitRunClock fitRunClock(const CalibrationSpec& spec, const Curve& measured) {
    FitRunClock c;
    c.end = measured.time.back() * spec.beta1Max / spec.beta1Reference;
    c.first = std::min(measured.time.front() * spec.beta1Min / spec.beta1Reference, 0.1 * c.end);
    const double decades = std::log10(c.end / c.first);
    c.count = std::max<std::int64_t>(
        static_cast<std::int64_t>(std::ceil(decades * spec.samplesPerDecade)) + 1, 2);
    return c;
}

/// Every override of a one-scene trial: the trial's, plus the fit-run clock.
std::vector<Override> sceneTrialOverrides(const CalibrationSpec& spec, std::uint64_t seed,
                                          const std::vector<double>& values) {
    std::vector<Override> o = trialOverrides(spec, seed, values, spec.seedLabelBase);
    const FitRunClock c = fitRunClock(spec, spec.measured);
    o.push_back({"corrosion.beta1", spec.beta1Reference});
    o.push_back({"clock.end_time", c.end});
    o.push_back({"output.first_time", c.first});
    o.push_back({"output.count", c.count});
    // The scene's own exact output times (a component's paper days) would lie outside a
    // shifted run: the trial's log-spaced samples are what the objective interpolates.
    o.push_back({"output.times", std::vector<double>{}});
    // Creep is monotone, so once a trial has passed stopFactor x the largest measured value,
    // every beta1 that maps a measured time beyond that point misses it by more than
    // (stopFactor - 1) x that value: the rest of the run cannot give the best fit
    // (docs/calibration.md, "Stopping a trial").
    if (spec.stopFactor > 0.0)
        o.push_back({"clock.stop_convergence", spec.stopFactor * peakOf(spec.measured)});
    return o;
}

/// Every override of target k's fitted component in one trial.
std::vector<Override> componentTrialOverrides(const CalibrationSpec& spec, std::size_t k,
                                              std::uint64_t seed,
                                              const std::vector<double>& values) {
    std::vector<Override> o = trialOverrides(
        spec, seed, values, spec.runTarget(k).test.component(spec.fittedComponent).seed);
    // A fitted beta1 of the component: its runs at beta1Reference (the fit-run clock is laid
    // over the test's settings in trialComponent).
    if (spec.beta1Fitted) o.push_back({"corrosion.beta1", spec.beta1Reference});
    // grain = 2 x (half-grain + contact) with both parts monotone from 0, so a component past
    // stopFactor x max |measured| / 2 puts the grain past stopFactor x max |measured|.
    // A prediction has no measurement to pass: its run goes to the end of the fit-run clock.
    if (spec.stopFactor > 0.0 && !spec.isPrediction(k))
        o.push_back({"clock.stop_convergence",
                     0.5 * spec.stopFactor * peakOf(spec.targets.at(k).measured)});
    return o;
}

GrainComponent otherComponent(GrainComponent c) {
    return c == GrainComponent::Contact ? GrainComponent::HalfGrain : GrainComponent::Contact;
}

/// A run's identity (KeptRuns.hpp): version, the scene text after the overrides, then the
/// settings a grain test lays over it (none for one scene), all numbers to 17 digits.
std::string identityOf(const std::string& sceneText, const GrainTestSettings* settings) {
    std::ostringstream os;
    os.precision(17);
    os << "agedem " << kVersion << ", kept-run format " << kKeptRunFormat << "\n" << sceneText;
    if (settings) {
        os << "\n# grain-test settings\nend_time = "
           << (settings->endTime ? *settings->endTime : -1.0)
           << "\nkind = " << (settings->kind ? static_cast<int>(*settings->kind) : -1)
           << "\nfirst_time = " << (settings->firstTime ? *settings->firstTime : -1.0)
           << "\ncount = " << (settings->count ? *settings->count : -1) << "\ntimes =";
        // Unset and set-but-empty differ (an empty list clears the components' own times);
        // unset keeps the layout of the records kept before the distinction existed.
        if (settings->times && settings->times->empty()) os << " []";
        for (double t : settings->times.value_or(std::vector<double>{})) os << " " << t;
        os << "\n";
        if (settings->seed) os << "seed = " << *settings->seed << "\n";
    }
    return os.str();
}

}  // namespace

ScenarioSpec CalibrationSpec::trialScene(std::uint64_t seed,
                                         const std::vector<double>& values) const {
    return sceneWithOverrides(base, sceneTrialOverrides(*this, seed, values),
                              file.string() + ": seed " + std::to_string(seed));
}

ScenarioSpec CalibrationSpec::trialComponent(std::size_t k, std::uint64_t seed,
                                             const std::vector<double>& values) const {
    const CalibrationTarget& t = runTarget(k);
    const std::string context =
        file.string() + ": test " + t.name + ": seed " + std::to_string(seed);
    ScenarioSpec s = grainTestComponent(
        t.test, fittedComponent, componentTrialOverrides(*this, k, seed, values), context, {});
    if (beta1Fitted) {
        // The test's own days would lie outside a shifted run: log-spaced samples over the
        // whole shift range instead, as on one scene.
        const FitRunClock c = fitRunClock(*this, t.measured);
        s.clock.endTime = c.end;
        s.output.firstTime = c.first;
        s.output.count = static_cast<int>(c.count);
        s.output.times.clear();
        setOutputTimes(s);
        try {
            s.clock.validate();
        } catch (const std::exception& e) {
            throw ScenarioError(context + ": " + e.what());
        }
    }
    return s;
}

std::string CalibrationSpec::trialSceneIdentity(std::uint64_t seed,
                                                const std::vector<double>& values) const {
    return identityOf(applyOverrides(base, sceneTrialOverrides(*this, seed, values),
                                     file.string() + ": seed " + std::to_string(seed)),
                      nullptr);
}

std::string CalibrationSpec::trialComponentIdentity(std::size_t k, std::uint64_t seed,
                                                    const std::vector<double>& values) const {
    const CalibrationTarget& t = runTarget(k);
    std::string id =
        identityOf(applyOverrides(readSceneSource(t.test.componentFile(fittedComponent)),
                                  componentTrialOverrides(*this, k, seed, values),
                                  file.string() + ": test " + t.name),
                   &t.test.settings);
    if (beta1Fitted) {
        const FitRunClock c = fitRunClock(*this, t.measured);
        std::ostringstream os;
        os.precision(17);
        os << "# fit-run clock\nend_time = " << c.end << "\nfirst_time = " << c.first
           << "\ncount = " << c.count << "\n";
        id += os.str();
    }
    return id;
}

ScenarioSpec CalibrationSpec::trialRun(std::size_t k, std::uint64_t seed,
                                       const std::vector<double>& values) const {
    return onTests() ? trialComponent(k, seed, values) : trialScene(seed, values);
}

std::string CalibrationSpec::trialRunIdentity(std::size_t k, std::uint64_t seed,
                                              const std::vector<double>& values) const {
    return onTests() ? trialComponentIdentity(k, seed, values) : trialSceneIdentity(seed, values);
}

std::string CalibrationSpec::fixedComponentIdentity(std::size_t k) const {
    const CalibrationTarget& t = runTarget(k);
    return identityOf(readSceneSource(t.test.componentFile(otherComponent(fittedComponent))).text,
                      &t.test.settings);
}

KeptRuns CalibrationSpec::keptRuns() const {
    if (!keepRuns || (outDir.empty() && runsDir.empty())) return KeptRuns{};
    return KeptRuns(runsDir.empty() ? outDir / "runs" : runsDir, checkpointInterval);
}

namespace {

/// The parameter values of every point of a planned calibration, the first parameter varying
/// slowest; one empty point without parameters.
std::vector<std::vector<double>> gridPoints(const CalibrationSpec& spec) {
    if (spec.parameters.empty()) return {std::vector<double>{}};
    std::vector<std::size_t> sizes;
    for (const CalibrationParameter& p : spec.parameters) sizes.push_back(p.values.size());
    std::vector<std::vector<double>> out;
    for (const std::vector<std::size_t>& index : detail::cartesianProduct(sizes)) {
        std::vector<double> values;
        for (std::size_t p = 0; p < index.size(); ++p)
            values.push_back(spec.parameters[p].values[index[p]]);
        out.push_back(std::move(values));
    }
    return out;
}

}  // namespace

std::string gridPointLabel(const CalibrationSpec& spec, const std::vector<double>& values) {
    std::string label;
    for (std::size_t p = 0; p < values.size() && p < spec.parameters.size(); ++p)
        label += (p ? ", " : "") + spec.parameters[p].key + " = " + formatNumber(values[p]);
    return label;
}

double CalibrationSpec::lastReadTime(std::size_t k) const {
    if (!onTests()) return measured.time.empty() ? 0.0 : measured.time.back();
    const CalibrationTarget& t = runTarget(k);
    double last = t.measured.time.empty() ? 0.0 : t.measured.time.back();
    // A fitted test is also read at its output times (the paper's day 25: provisionalFits).
    for (double time : t.test.component(fittedComponent).output.times) last = std::max(last, time);
    return last;
}

double pauseToCover(const CalibrationSpec& spec, const PlannedRun& p, double cover) {
    if (!(p.lastReadTime > 0.0) || !(cover < spec.beta1Max)) return 0.0;
    return p.lastReadTime * (cover / spec.beta1Reference);
}

std::vector<PlannedRun> plannedRuns(const CalibrationSpec& spec) {
    std::vector<PlannedRun> out;
    // An optimiser's runs depend on each other; a grid's, or a beta1-only fit's single trial,
    // do not.
    if (!spec.plansRuns()) return out;
    const std::vector<std::vector<double>> points = gridPoints(spec);
    const std::size_t tests = spec.onTests() ? spec.runTargetCount() : 1;
    for (std::size_t k = 0; k < tests; ++k)
        for (std::uint64_t seed : spec.seeds)
            for (const std::vector<double>& values : points) {
                std::string label =
                    (spec.onTests() ? (spec.isPrediction(k) ? "prediction " : "test ") +
                                          spec.runTarget(k).name + ", "
                                    : "") +
                    "seed " + std::to_string(seed);
                if (!values.empty()) label += ", " + gridPointLabel(spec, values);
                PlannedRun r;
                r.label = std::move(label);
                r.identity = spec.trialRunIdentity(k, seed, values);
                r.scene = spec.trialRun(k, seed, values);
                r.lastReadTime = spec.lastReadTime(k);
                out.push_back(std::move(r));
            }
    return out;
}

const ScenarioSpec& CalibrationSpec::fixedComponent(std::size_t k) const {
    return runTarget(k).test.component(otherComponent(fittedComponent));
}

CalibrationSpec parseCalibrationText(const std::string& text, const fs::path& file) {
    const toml::table root = detail::parseToml(text, file);
    detail::Keys top(root, "", file);
    const std::int64_t version = top.integer("schema_version", -1, -1, 1000);
    if (version == -1) top.fail("schema_version", "missing (this agedem reads schema_version = 1)");
    if (version != kCalibrationSchemaVersion)
        top.fail("schema_version",
                 "unsupported version " + std::to_string(version) + " (this agedem reads 1)");
    CalibrationSpec s;
    s.file = file;
    top.text("description", "");
    const auto scene = top.text("scene");
    const toml::array* tests = top.array("tests");
    if (scene && tests) top.fail("tests", "give either scene (one scene) or tests (grain tests)");
    if (!scene && !tests)
        top.fail("scene", "missing (the scene file, or tests = [...], relative to this file)");
    ScenarioSpec baseSpec;
    if (tests) {
        const std::string component = top.text("component", "contact", {"contact", "halfgrain"});
        s.fittedComponent =
            component == "contact" ? GrainComponent::Contact : GrainComponent::HalfGrain;
        std::set<std::string> names;
        // One entry of `tests` or `predict`: the grain test, named by its letter.
        const auto readTest = [&](const toml::node& e, const char* key) {
            const auto path = e.value<std::string>();
            if (!path) top.fail(key, "must be an array of grain-test file paths");
            CalibrationTarget t;
            t.test = parseGrainTestFile(detail::besideFile(file, *path));
            t.name = t.test.test.empty() ? t.test.name : t.test.test;
            return t;
        };
        for (const auto& e : *tests) {
            CalibrationTarget t = readTest(e, "tests");
            if (t.test.measured.empty())
                top.fail("tests", t.test.file.string() +
                                      " has no [measured] table: nothing to score the fit on");
            if (!names.insert(t.name).second) top.fail("tests", "duplicate test " + t.name);
            for (const MeasuredPoint& m : t.test.measured) {
                t.measured.time.push_back(m.time);
                t.measured.convergence.push_back(m.convergence);
            }
            s.targets.push_back(std::move(t));
        }
        if (s.targets.empty()) top.fail("tests", "must list at least one grain test");
        baseSpec = s.targets[0].test.component(s.fittedComponent);
        if (const toml::array* predict = top.array("predict")) {
            for (const auto& e : *predict) {
                CalibrationTarget t = readTest(e, "predict");
                if (!names.insert(t.name).second)
                    top.fail("predict", "test " + t.name + " is already fitted or predicted");
                // The prediction is read at the test's exact output times (the paper's days).
                t.measured.time = t.test.component(s.fittedComponent).output.times;
                std::sort(t.measured.time.begin(), t.measured.time.end());
                if (t.measured.time.empty() || !(t.measured.time.front() > 0.0))
                    top.fail("predict", t.test.file.string() +
                                            " has no output times > 0 s to predict at "
                                            "([output] times)");
                s.predictions.push_back(std::move(t));
            }
        }
    } else {
        s.base = readSceneSource(detail::besideFile(file, *scene));
        baseSpec = parseScenarioText(s.base.text, s.base.file);
        if (!baseSpec.corrosion)
            top.fail("scene",
                     s.base.file.string() + " has no [corrosion] table: nothing to calibrate");
    }
    s.outDir = top.text("out", "out/" + file.stem().string());
    s.samplesPerDecade = static_cast<int>(top.integer("samples_per_decade", 10, 1, 1000));
    s.stopFactor = top.number("stop_factor", s.stopFactor);
    if (!(s.stopFactor == 0.0 || s.stopFactor >= 2.0))
        top.fail("stop_factor", "must be 0 (never stop a trial) or >= 2");
    s.concurrent = static_cast<int>(top.integer("concurrent", 0, 0, 4096));
    s.threadsPerRun = static_cast<int>(top.integer("threads_per_run", 0, 0, 256));
    s.keepRuns = top.boolean("keep_runs", s.keepRuns);
    s.runsDir = top.text("runs", "");
    s.checkpointInterval = top.number("checkpoint_interval", s.checkpointInterval);
    if (!(s.checkpointInterval >= 0.0 && s.checkpointInterval <= 86400.0 * 365.0))
        top.fail("checkpoint_interval", "must be >= 0 s of wall time (0: no checkpoints)");
    if (top.array("seeds") && top.array("seed_offsets"))
        top.fail("seed_offsets", "and seeds exclude each other: give one of them");
    if (const toml::array* offsets = top.array("seed_offsets")) {
        // Each scene at its own seed + the offset: on tests whose scenes have seeds of their
        // own, a second seed without changing the first's runs (offset 0).
        s.scenesKeepTheirSeeds = true;
        s.seedLabelBase = baseSpec.seed;
        std::set<std::int64_t> seen;
        for (const auto& e : *offsets) {
            const auto v = e.value_exact<std::int64_t>();
            if (!v || *v < 0 || *v > 1000000)
                top.fail("seed_offsets", "must be an array of integers in [0, 1e6]");
            if (!seen.insert(*v).second)
                top.fail("seed_offsets", "duplicate offset " + std::to_string(*v));
            s.seeds.push_back(baseSpec.seed + static_cast<std::uint64_t>(*v));
        }
        if (s.seeds.empty()) top.fail("seed_offsets", "must list at least one offset");
    } else if (const toml::array* seeds = top.array("seeds")) {
        std::set<std::uint64_t> seen;
        for (const auto& e : *seeds) {
            const auto v = e.value_exact<std::int64_t>();
            if (!v || *v < 0) top.fail("seeds", "must be an array of integers >= 0");
            if (!seen.insert(static_cast<std::uint64_t>(*v)).second)
                top.fail("seeds", "duplicate seed " + std::to_string(*v));
            s.seeds.push_back(static_cast<std::uint64_t>(*v));
        }
        if (s.seeds.empty()) top.fail("seeds", "must list at least one seed");
    } else {
        // Without seeds every run keeps its scene's seed: on tests, each test its own
        // packing (the fit is labelled with the first test's seed).
        s.seeds.push_back(baseSpec.seed);
        s.scenesKeepTheirSeeds = true;
        s.seedLabelBase = baseSpec.seed;
    }
    if (const toml::table* set = top.table("set")) {
        std::vector<std::pair<std::string, const toml::node*>> leaves;
        detail::flatten(*set, "", leaves);
        for (const auto& [key, node] : leaves) {
            // On tests beta1 is each scene's (no time shift), so `set` may give it.
            if (kOwnedKeys.count(key) && !(tests && key == "corrosion.beta1"))
                top.fail("set." + key, "is set by the calibration for every run");
            s.set.push_back({key, detail::overrideValue(*node, file, "set." + key)});
        }
    }

    const toml::table* measured = top.table("measured");
    if (tests && measured)
        top.fail("measured", "the grain tests carry their own [measured] curves");
    if (!tests && !measured)
        top.fail("measured", "missing table [measured] (time_s, convergence_m)");
    if (measured) {
        detail::Keys r(*measured, "measured", file);
        s.measured.time = r.numbers("time_s");
        s.measured.convergence = r.numbers("convergence_m");
        checkCurve(r, s.measured);
        r.rejectUnknown();
    }

    if (const toml::table* b = top.table("beta1")) {
        detail::Keys r(*b, "beta1", file);
        s.beta1Fitted = true;
        s.beta1Min = r.requiredNumber("min");
        s.beta1Max = r.requiredNumber("max");
        if (!(s.beta1Min > 0.0)) r.fail("min", "must be > 0 m/s");
        if (!(s.beta1Max >= s.beta1Min)) r.fail("max", "must be >= beta1.min");
        s.beta1Reference = r.number("reference", std::sqrt(s.beta1Min * s.beta1Max));
        if (!(s.beta1Reference > 0.0)) r.fail("reference", "must be > 0 m/s");
        r.rejectUnknown();
    } else {
        s.beta1Min = s.beta1Max = s.beta1Reference = baseSpec.corrosion->beta1;
    }

    if (const toml::array* params = top.array("parameter")) {
        std::set<std::string> keys;
        for (std::size_t k = 0; k < params->size(); ++k) {
            const std::string where = "parameter[" + std::to_string(k) + "]";
            const toml::table* t = (*params)[k].as_table();
            if (!t) top.fail(where, "must be a table ([[parameter]])");
            detail::Keys r(*t, where, file);
            CalibrationParameter p;
            const auto key = r.text("key");
            if (!key) r.fail("key", "missing (a dotted scene key, e.g. \"corrosion.beta2\")");
            p.key = *key;
            if (p.key == "corrosion.beta1")
                r.fail("key", "corrosion.beta1 is fitted by the time shift: use a [beta1] table");
            if (kOwnedKeys.count(p.key)) r.fail("key", p.key + " is set by the calibration");
            if (!keys.insert(p.key).second) r.fail("key", "duplicate parameter " + p.key);
            p.min = r.requiredNumber("min");
            p.max = r.requiredNumber("max");
            if (!(p.max > p.min)) r.fail("max", "must be > min");
            p.logScale = r.boolean("log", false);
            if (p.logScale && !(p.min > 0.0)) r.fail("min", "must be > 0 with log = true");
            p.start = r.number("start");
            if (p.start && !(*p.start >= p.min && *p.start <= p.max))
                r.fail("start", "must be in [min, max]");
            if (const toml::table* tied = r.table("tied")) {
                std::vector<std::pair<std::string, const toml::node*>> leaves;
                detail::flatten(*tied, "", leaves);
                for (const auto& [tiedKey, node] : leaves) {
                    const auto factor = node->value<double>();
                    if (!factor || !std::isfinite(*factor))
                        r.fail("tied." + tiedKey, "must be a number (the factor on the value)");
                    if (tiedKey == "corrosion.beta1" || kOwnedKeys.count(tiedKey))
                        r.fail("tied." + tiedKey, "is set by the calibration");
                    if (!keys.insert(tiedKey).second)
                        r.fail("tied." + tiedKey, "is already fitted or tied");
                    p.tied.emplace_back(tiedKey, *factor);
                }
            }
            p.values = r.numbers("values");
            for (const double v : p.values)
                if (!(v >= p.min && v <= p.max))
                    r.fail("values", "every value must be in [min, max]");
            r.rejectUnknown();
            s.parameters.push_back(p);
        }
    }
    if (s.parameters.empty() && !s.beta1Fitted)
        top.fail("parameter", "nothing to fit: add a [beta1] table or [[parameter]] tables");
    if (const toml::table* opt = top.table("optimizer")) {
        detail::Keys r(*opt, "optimizer", file);
        const std::string method = r.text("method", "bobyqa", {"bobyqa", "nelder-mead", "grid"});
        s.method = method == "nelder-mead" ? OptimizerMethod::NelderMead
                   : method == "grid"      ? OptimizerMethod::Grid
                                           : OptimizerMethod::Bobyqa;
        s.maxEvaluations =
            static_cast<int>(r.integer("max_evaluations", s.maxEvaluations, 1, 100000));
        s.tolerance = r.number("tolerance", s.tolerance);
        if (!(s.tolerance > 0.0 && s.tolerance < 1.0)) r.fail("tolerance", "must be in (0, 1)");
        r.rejectUnknown();
    }
    top.rejectUnknown();
    // A prediction is one run at beta1Reference read at every fitted beta1 (at every point of a
    // grid, read at the seed's best point): an optimiser's other parameters would need a run of
    // their own at the fit.
    if (!s.predictions.empty() && !(s.beta1Fitted && s.plansRuns()))
        top.fail("predict",
                 "needs a calibration that fits beta1 by the time shift on planned runs ([beta1], "
                 "and no [[parameter]] or a grid of them)");
    for (std::size_t k = 0; k < s.parameters.size(); ++k) {
        const std::string where = "parameter[" + std::to_string(k) + "].values";
        const bool grid = s.method == OptimizerMethod::Grid;
        if (grid && s.parameters[k].values.empty())
            top.fail(where, "missing: method = \"grid\" runs every listed value");
        if (!grid && !s.parameters[k].values.empty())
            top.fail(where, "only with [optimizer] method = \"grid\"");
    }

    // Every parameter at its bounds and start through the scenario parser now, so that a key the
    // scene does not know or a bound it rejects fails before any run.
    std::vector<double> lo, hi, start;
    for (const CalibrationParameter& p : s.parameters) {
        lo.push_back(p.min);
        hi.push_back(p.max);
        start.push_back(p.start.value_or(fromUnit(p, 0.5)));
    }
    for (const auto* v : {&lo, &hi, &start}) {
        if (!s.onTests()) s.trialScene(s.seeds.front(), *v);
        for (std::size_t k = 0; k < s.runTargetCount(); ++k)
            s.trialComponent(k, s.seeds.front(), *v);
    }
    if (s.onTests() && s.beta1Fitted)
        for (const Override& o : s.set)
            if (o.key == "corrosion.beta1")
                top.fail("set.corrosion.beta1", "is fitted by the [beta1] table");
    // On tests without [beta1] the reported beta1 is the one the trials run with (after `set`):
    // the first test's.
    if (s.onTests() && !s.beta1Fitted)
        s.beta1Min = s.beta1Max = s.beta1Reference =
            s.trialComponent(0, s.seeds.front(), start).corrosion->beta1;
    return s;
}

CalibrationSpec parseCalibrationFile(const fs::path& file) {
    return parseCalibrationText(detail::fileText(file, "calibration file"), file);
}

double interpolateCurve(const std::vector<corrosion::ConvergenceSample>& samples, double t) {
    if (samples.empty() || !(t > 0.0)) return samples.empty() ? 0.0 : samples.front().convergence;
    if (t >= samples.back().time) return samples.back().convergence;
    std::size_t k = 1;
    while (samples[k].time < t) ++k;  // samples[k-1].time < t <= samples[k].time
    const auto& a = samples[k - 1];
    const auto& b = samples[k];
    const double w = a.time > 0.0 ? std::log(t / a.time) / std::log(b.time / a.time)
                                  : t / b.time;  // linear from the t = 0 equilibrium
    return a.convergence + w * (b.convergence - a.convergence);
}

double curveObjective(const std::vector<corrosion::ConvergenceSample>& samples, double timeScale,
                      const Curve& measured) {
    double sum = 0.0, peak = 0.0;
    for (std::size_t i = 0; i < measured.time.size(); ++i) {
        const double d =
            interpolateCurve(samples, measured.time[i] * timeScale) - measured.convergence[i];
        sum += d * d;
        peak = std::max(peak, std::abs(measured.convergence[i]));
    }
    return std::sqrt(sum / static_cast<double>(measured.time.size())) / peak;
}

Beta1Fit fitBeta1(const std::vector<corrosion::ConvergenceSample>& samples,
                  const CalibrationSpec& spec) {
    return minimiseOverBeta1(
        [&](double timeScale) { return curveObjective(samples, timeScale, spec.measured); }, spec);
}

namespace {

/// The search of minimiseOverBeta1 on [beta1Min, beta1Max] (m/s, 0 < min < max).
Beta1Fit minimiseOverBeta1Range(const std::function<double(double)>& objectiveOfTimeScale,
                                double beta1Min, double beta1Max, double beta1Reference) {
    auto objectiveAt = [&](double logBeta1) {
        return objectiveOfTimeScale(std::exp(logBeta1) / beta1Reference);
    };
    const double lo = std::log(beta1Min), hi = std::log(beta1Max);
    const double h = (hi - lo) / (kBeta1ScanPoints - 1);
    int best = 0;
    double bestF = std::numeric_limits<double>::infinity();
    for (int k = 0; k < kBeta1ScanPoints; ++k) {
        const double f = objectiveAt(lo + h * k);
        if (f < bestF) {
            bestF = f;
            best = k;
        }
    }
    double bestX = lo + h * best;
    // Golden section on the bracket of the best scan point.
    double a = std::max(lo, bestX - h), b = std::min(hi, bestX + h);
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = objectiveAt(c), fd = objectiveAt(d);
    for (int it = 0; it < kGoldenIterations; ++it) {
        if (fc <= fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = objectiveAt(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = objectiveAt(d);
        }
    }
    if (fc < bestF) {
        bestF = fc;
        bestX = c;
    }
    if (fd < bestF) {
        bestF = fd;
        bestX = d;
    }
    return {std::exp(bestX), bestF};
}

/// A best beta1 at the top of a range cut short by a run still under way (within the golden
/// section's resolution of it): the objective was still falling there.
bool atCoverageEdge(const Beta1Fit& fit, double coveredBeta1, const CalibrationSpec& spec) {
    return coveredBeta1 < spec.beta1Max && std::log(coveredBeta1 / fit.beta1) < 1e-3;
}

}  // namespace

Beta1Fit minimiseOverBeta1(const std::function<double(double)>& objectiveOfTimeScale,
                           const CalibrationSpec& spec) {
    if (!spec.beta1Fitted || spec.beta1Min == spec.beta1Max) {
        const double b = spec.beta1Fitted ? spec.beta1Min : spec.beta1Reference;
        return {b, objectiveOfTimeScale(b / spec.beta1Reference)};
    }
    return minimiseOverBeta1Range(objectiveOfTimeScale, spec.beta1Min, spec.beta1Max,
                                  spec.beta1Reference);
}

namespace {

std::string evaluationsCsv(const CalibrationSpec& spec,
                           const std::vector<Evaluation>& evaluations) {
    std::ostringstream ev;
    ev << "seed,evaluation";
    for (const CalibrationParameter& p : spec.parameters) ev << "," << p.key;
    ev << ",beta1_m_per_s,objective,completed,wall_s,message\n";
    for (const Evaluation& e : evaluations) {
        ev << e.seed << "," << e.index;
        for (double v : e.values) ev << "," << formatNumber(v);
        ev << "," << formatNumber(e.beta1) << "," << formatNumber(e.objective) << ","
           << (e.completed ? 1 : 0) << "," << formatNumber(e.wallSeconds) << ","
           << csvCell(e.message) << "\n";
    }
    return ev.str();
}

/// grain = 2 x (half-grain + contact) at time t (paper section 4.3), the two curves
/// interpolated on their own samples (a stopped trial holds its last value). The fitted
/// component ran at beta1Reference: with a fitted beta1 it is read at t beta1 / beta1Reference
/// (timeScale; the time-scale identity), the fixed one at t.
double grainAt(const std::vector<corrosion::ConvergenceSample>& fitted,
               const std::vector<corrosion::ConvergenceSample>& fixed, double t, double timeScale) {
    return 2.0 * (interpolateCurve(fitted, t * timeScale) + interpolateCurve(fixed, t));
}

/// The grain curve of one trial on the times of the fitted run's samples (mapped to the data's
/// time axis).
Curve grainCurve(const std::vector<corrosion::ConvergenceSample>& fitted,
                 const std::vector<corrosion::ConvergenceSample>& fixed, double timeScale) {
    Curve c;
    for (const auto& smp : fitted) {
        if (smp.time <= 0.0) continue;
        const double t = smp.time / timeScale;
        c.time.push_back(t);
        c.convergence.push_back(grainAt(fitted, fixed, t, timeScale));
    }
    return c;
}

/// Test k's grain model minus its measurement at the measured times, for a run of its fitted
/// component (m).
std::vector<double> testResiduals(const CalibrationSpec& spec, std::size_t k,
                                  const std::vector<corrosion::ConvergenceSample>& run,
                                  const std::vector<corrosion::ConvergenceSample>& fixed,
                                  double timeScale) {
    const Curve& m = spec.targets[k].measured;
    std::vector<double> r;
    for (std::size_t i = 0; i < m.time.size(); ++i)
        r.push_back(grainAt(run, fixed, m.time[i], timeScale) - m.convergence[i]);
    return r;
}

/// Test k's objective: the RMS of its residuals over max |measured|.
double testObjective(const CalibrationSpec& spec, const std::vector<double>& residuals,
                     std::size_t k) {
    double sum = 0.0;
    for (double d : residuals) sum += d * d;
    return std::sqrt(sum / static_cast<double>(residuals.size())) /
           peakOf(spec.targets[k].measured);
}

/// The RMS of the tests' objectives: each test weighs the same whatever the size of its
/// convergence. runs[k] is test k's fitted component at beta1Reference, read at timeScale.
double testsObjective(const CalibrationSpec& spec,
                      const std::vector<std::vector<corrosion::ConvergenceSample>>& runs,
                      const std::vector<std::vector<corrosion::ConvergenceSample>>& fixed,
                      double timeScale) {
    double sum = 0.0;
    for (std::size_t k = 0; k < runs.size(); ++k) {
        const double j =
            testObjective(spec, testResiduals(spec, k, runs[k], fixed[k], timeScale), k);
        sum += j * j;
    }
    return std::sqrt(sum / static_cast<double>(runs.size()));
}

/// m/s: the largest beta1 (at most beta1Max) at which a run at beta1Reference whose last sample
/// is `samples` reaches measured time t (docs/calibration.md, "The time-scale identity"); 0
/// without samples.
double beta1Reaching(const CalibrationSpec& spec,
                     const std::vector<corrosion::ConvergenceSample>& samples, double t) {
    if (samples.empty()) return 0.0;
    return std::min(spec.beta1Max, spec.beta1Reference * samples.back().time / t);
}

struct FitState {
    const CalibrationSpec* spec = nullptr;
    const FixedCurves* fixed = nullptr;
    const KeptRuns* kept = nullptr;
    std::uint64_t seed = 0;
    int threads = 0;
    SeedFit fit;
    /// The best evaluation's runs: one on a scene, one per target on tests.
    std::vector<std::vector<corrosion::ConvergenceSample>> bestSamples;
    double best = std::numeric_limits<double>::infinity();

    /// Every run of one evaluation: the scene, or the fitted component of every test. Returns
    /// false (with the message) when one does not complete. In a fit by the time shift on planned
    /// runs (CalibrationSpec::readsRunsPartWay) a run that failed part-way still counts up to its
    /// last sample, which bounds the beta1 scored: `reach` (m/s) becomes the largest beta1 at which
    /// every run reaches its last measured time (beta1Max when every run completed;
    /// docs/calibration.md, "When a model fails").
    bool runAll(const std::vector<double>& values,
                std::vector<std::vector<corrosion::ConvergenceSample>>& samples,
                std::string& message, double& wallSeconds, double& reach) const {
        const std::size_t n = spec->onTests() ? spec->targets.size() : 1;
        const bool partialAllowed = spec->readsRunsPartWay();
        reach = spec->beta1Max;
        for (std::size_t k = 0; k < n; ++k) {
            ScenarioSpec scene = spec->trialRun(k, seed, values);
            if (threads > 0) scene.threads = threads;
            KeptRun run = kept->run(scene, spec->trialRunIdentity(k, seed, values));
            // The clocks' messages (a stop, a failure) of every run, named by test on tests.
            wallSeconds += run.wallSeconds;
            if (!run.message.empty())
                message += (message.empty() ? "" : "; ") +
                           (spec->onTests() ? "test " + spec->targets[k].name + ": " : "") +
                           run.message;
            if (!run.completed) {
                if (!partialAllowed || run.samples.empty()) return false;
                const Curve& measured =
                    spec->onTests() ? spec->targets[k].measured : spec->measured;
                const double last = *std::max_element(measured.time.begin(), measured.time.end());
                reach = std::min(reach, beta1Reaching(*spec, run.samples, last));
                if (!(reach >= spec->beta1Min)) return false;
            }
            samples.push_back(std::move(run.samples));
        }
        return true;
    }

    double evaluate(const std::vector<double>& values) {
        Evaluation e;
        e.seed = seed;
        e.index = static_cast<int>(fit.evaluations.size());
        e.values = values;
        e.objective = kFailedRunObjective;
        e.beta1 = std::numeric_limits<double>::quiet_NaN();
        std::vector<std::vector<corrosion::ConvergenceSample>> samples;
        try {
            // wall_s: what the runs took when they ran (a kept run costs nothing now).
            double reach = spec->beta1Max;
            e.completed = runAll(values, samples, e.message, e.wallSeconds, reach);
            if (e.completed) {
                // On tests the RMS of the tests' objectives: each test weighs the same whatever
                // the size of its convergence. A fitted beta1 (one for the component of every
                // test) by the time shift of the runs, as on one scene.
                const auto objectiveOf = [&](double timeScale) {
                    return spec->onTests()
                               ? testsObjective(*spec, samples, fixed->samples, timeScale)
                               : curveObjective(samples.front(), timeScale, spec->measured);
                };
                const Beta1Fit b = reach < spec->beta1Max
                                       ? minimiseOverBeta1Range(objectiveOf, spec->beta1Min, reach,
                                                                spec->beta1Reference)
                                       : minimiseOverBeta1(objectiveOf, *spec);
                e.objective = b.objective;
                e.beta1 = b.beta1;
                if (reach < spec->beta1Max)
                    e.message += std::string(e.message.empty() ? "" : "; ") +
                                 "beta1 scored up to " + formatNumber(reach) +
                                 " m/s, where a run that failed still reaches its last measured "
                                 "time" +
                                 (atCoverageEdge(b, reach, *spec) ? " (the best lies there)" : "");
            }
        } catch (const std::exception& ex) {
            e.completed = false;
            e.message = ex.what();
        }
        if (e.completed && e.objective < best) {
            best = e.objective;
            fit.values = values;
            fit.beta1 = e.beta1;
            fit.objective = e.objective;
            bestSamples = std::move(samples);
        }
        {
            // One line per run: a paper-scale fit takes hours, and its user must see it move.
            std::string trial;
            for (std::size_t k = 0; k < e.values.size(); ++k)
                trial += spec->parameters[k].key + " = " + formatNumber(e.values[k]) + ", ";
            logger()->info(
                "calibrate: seed {} run {}: {}beta1 {} m/s, objective {:.4g}, {:.0f} s{}", seed,
                e.index, trial, formatNumber(e.beta1), e.objective, e.wallSeconds,
                e.completed ? "" : " (" + e.message + ")");
        }
        fit.evaluations.push_back(e);
        // The seed's evaluations so far, rewritten atomically after every run: a killed fit of
        // hours keeps every run it finished (the final evaluations.csv gathers all seeds).
        if (!spec->outDir.empty()) {
            std::filesystem::create_directories(spec->outDir);
            writeAtomically(spec->outDir / ("seed-" + std::to_string(seed) + "-evaluations.csv"),
                            evaluationsCsv(*spec, fit.evaluations));
        }
        return e.objective;
    }
};

double nloptObjective(unsigned n, const double* x, double* grad, void* data) {
    (void)grad;  // derivative-free methods only
    auto* st = static_cast<FitState*>(data);
    std::vector<double> values(n);
    for (unsigned k = 0; k < n; ++k) values[k] = fromUnit(st->spec->parameters[k], x[k]);
    return st->evaluate(values);
}

}  // namespace

SeedFit fitSeed(const CalibrationSpec& spec, std::uint64_t seed, int threads,
                const FixedCurves& fixed, const KeptRuns& kept) {
    if (spec.onTests() && fixed.samples.size() != spec.runTargetCount())
        throw std::invalid_argument(
            "fitSeed: a calibration on tests needs runFixedComponents' curves");
    FitState st;
    st.spec = &spec;
    st.fixed = &fixed;
    st.kept = &kept;
    st.seed = seed;
    st.threads = threads;
    st.fit.seed = seed;
    const unsigned n = static_cast<unsigned>(spec.parameters.size());
    if (n == 0) {
        st.evaluate({});
        st.fit.result = "beta1 only: one run";
    } else if (spec.method == OptimizerMethod::Grid) {
        // Every combination, the first parameter varying slowest; the best run is kept by
        // evaluate() as with an optimiser.
        std::vector<std::size_t> sizes;
        for (const CalibrationParameter& p : spec.parameters) sizes.push_back(p.values.size());
        const auto points = detail::cartesianProduct(sizes);
        for (const auto& index : points) {
            std::vector<double> values(n);
            for (unsigned k = 0; k < n; ++k) values[k] = spec.parameters[k].values[index[k]];
            st.evaluate(values);
        }
        st.fit.result = "grid: " + std::to_string(points.size()) + " points";
    } else {
        // The optimiser works on the unit cube (each parameter's range, or log range, mapped to
        // [0, 1]) so that one tolerance and one initial step fit every parameter.
        nlopt_opt opt = nlopt_create(
            spec.method == OptimizerMethod::NelderMead ? NLOPT_LN_NELDERMEAD : NLOPT_LN_BOBYQA, n);
        std::vector<double> lo(n, 0.0), hi(n, 1.0), x(n), step(n, 0.25);
        for (unsigned k = 0; k < n; ++k) {
            const CalibrationParameter& p = spec.parameters[k];
            x[k] = p.start ? toUnit(p, *p.start) : 0.5;
        }
        nlopt_set_lower_bounds(opt, lo.data());
        nlopt_set_upper_bounds(opt, hi.data());
        nlopt_set_min_objective(opt, nloptObjective, &st);
        nlopt_set_maxeval(opt, spec.maxEvaluations);
        nlopt_set_xtol_abs1(opt, spec.tolerance);
        nlopt_set_stopval(opt, 0.0);
        nlopt_set_initial_step(opt, step.data());
        double f = 0.0;
        const nlopt_result r = nlopt_optimize(opt, x.data(), &f);
        nlopt_destroy(opt);
        st.fit.result = resultText(r);
    }
    SeedFit& fit = st.fit;
    if (!std::isfinite(st.best)) {
        fit.objective = kFailedRunObjective;
        fit.beta1 = std::numeric_limits<double>::quiet_NaN();
        fit.result += "; no run completed";
        return fit;
    }
    if (spec.onTests()) {
        const double timeScale = fit.beta1 / spec.beta1Reference;
        for (std::size_t k = 0; k < spec.targets.size(); ++k) {
            TargetFit t;
            t.name = spec.targets[k].name;
            t.residuals = testResiduals(spec, k, st.bestSamples[k], fixed.samples[k], timeScale);
            t.objective = testObjective(spec, t.residuals, k);
            t.fitted = grainCurve(st.bestSamples[k], fixed.samples[k], timeScale);
            fit.targets.push_back(std::move(t));
        }
        // The predicted tests at this seed's beta1, by the same time shift (their runs are
        // planned with the trial's, so they are read from the store here).
        for (std::size_t k = spec.targets.size(); k < spec.runTargetCount(); ++k) {
            TargetPrediction p;
            p.name = spec.runTarget(k).name;
            try {
                // At the seed's best grid point (no values without parameters).
                ScenarioSpec scene = spec.trialComponent(k, seed, fit.values);
                if (threads > 0) scene.threads = threads;
                const KeptRun run =
                    kept.run(scene, spec.trialComponentIdentity(k, seed, fit.values));
                p.completed = run.completed;
                p.message = run.message;
                // A run that ended in a failure (a model that lost its equilibrium) still holds
                // valid equilibria up to its last sample: at this beta1 the measured times it
                // reaches are predicted, the later ones are not (docs/calibration.md,
                // "Predictions").
                const double reached = run.samples.empty() ? 0.0 : run.samples.back().time;
                for (double t : spec.runTarget(k).measured.time) {
                    if (!run.completed && !(t * timeScale <= reached)) break;
                    p.time.push_back(t);
                    p.grain.push_back(grainAt(run.samples, fixed.samples[k], t, timeScale));
                }
            } catch (const std::exception& ex) {
                p.completed = false;
                p.message = ex.what();
            }
            fit.predictions.push_back(std::move(p));
        }
        return fit;
    }
    // The best run on the fitted beta1's time axis: a sample at run time u is at t = u
    // beta1_ref / beta1.
    TargetFit t;
    t.name = "scene";
    t.objective = fit.objective;
    const auto& best = st.bestSamples.front();
    const double toData = spec.beta1Reference / fit.beta1;
    for (const auto& smp : best) {
        if (smp.time <= 0.0) continue;
        t.fitted.time.push_back(smp.time * toData);
        t.fitted.convergence.push_back(smp.convergence);
    }
    for (std::size_t i = 0; i < spec.measured.time.size(); ++i)
        t.residuals.push_back(interpolateCurve(best, spec.measured.time[i] / toData) -
                              spec.measured.convergence[i]);
    fit.targets.push_back(std::move(t));
    return fit;
}

std::vector<CalibrationRunStatus> calibrationStatus(const CalibrationSpec& spec) {
    const KeptRuns kept = spec.keptRuns();
    std::vector<CalibrationRunStatus> out;
    for (const PlannedRun& p : fixedComponentRuns(spec, {}))
        out.push_back({p.label, p.scene.clock.stopConvergence, kept.status(p.identity)});
    for (const PlannedRun& p : plannedRuns(spec))
        out.push_back({p.label, p.scene.clock.stopConvergence, kept.status(p.identity)});
    return out;
}

namespace {

/// The last sample of a run at or before run time u (the first when u precedes it).
const corrosion::ConvergenceSample& sampleAtOrBefore(
    const std::vector<corrosion::ConvergenceSample>& run, double u) {
    auto it = std::upper_bound(
        run.begin(), run.end(), u,
        [](double x, const corrosion::ConvergenceSample& smp) { return x < smp.time; });
    return it == run.begin() ? run.front() : *(it - 1);
}

/// The fitted component's contact points and failures where point pt is read at beta1.
void recordStateAt(ProvisionalPoint& pt, const std::vector<corrosion::ConvergenceSample>& run,
                   double beta1, double beta1Reference) {
    if (run.empty()) return;
    const corrosion::ConvergenceSample& smp =
        sampleAtOrBefore(run, pt.time * (beta1 / beta1Reference));
    pt.stateTime = smp.time / (beta1 / beta1Reference);
    pt.contactsAtJoint = smp.platenContacts;
    pt.failuresAtJoint = smp.failures;
    pt.failuresByCauseAtJoint = smp.failuresByCause;
}

/// A run's samples so far, from where it stands in the store: a completed run's, an
/// interrupted one's up to its last checkpoint, or a failed one's up to its failure (none for
/// a run not started).
struct RunSoFar {
    std::vector<corrosion::ConvergenceSample> samples;
    bool finished = false, failed = false;
    std::string message;  ///< why a failed run did not complete
};

RunSoFar runSoFar(const KeptRunStatus& st) {
    RunSoFar r;
    if (st.state == KeptRunStatus::State::Completed) {
        r.samples = st.kept->samples;
        r.finished = true;
    } else if (st.state == KeptRunStatus::State::Failed) {
        r.samples = st.kept->samples;
        r.failed = true;
        r.message = st.kept->message;
    } else if (st.state == KeptRunStatus::State::InProgress) {
        r.samples = st.checkpoint->samples;
    }
    return r;
}

/// The beta1 up to which a measured time maps onto the run so far: t beta1 / beta1Reference on
/// the run's clock (docs/calibration.md, "The time-scale identity"); a completed run (or one
/// stopped past the fit's reach) covers every beta1 as the final fit will.
double coveredAt(const CalibrationSpec& spec, const RunSoFar& run, double measuredTime) {
    return run.finished ? spec.beta1Max : beta1Reaching(spec, run.samples, measuredTime);
}

/// A provisional curve's run so far: where it has reached and its contact points at t = 0.
ProvisionalTarget describedTarget(const std::string& name, const RunSoFar& run) {
    ProvisionalTarget t;
    t.name = name;
    if (!run.samples.empty()) {
        t.reachedTime = run.samples.back().time;
        t.contactsAtStart = run.samples.front().platenContacts;
    }
    if (run.failed) t.endedBecause = run.message;
    return t;
}

/// The provisional fit of one seed at one grid point (provisionalFits): `fixed` holds each
/// run target's fixed-component curve (empty where it has not completed), `fixedMissing` why
/// the fit cannot be scored yet (empty when it can).
ProvisionalFit provisionalFitAt(const CalibrationSpec& spec, const KeptRuns& kept,
                                const std::vector<std::vector<corrosion::ConvergenceSample>>& fixed,
                                const std::string& fixedMissing, std::uint64_t seed,
                                const std::vector<double>& values,
                                std::optional<double> askedBeta1) {
    const std::size_t n = spec.onTests() ? spec.targets.size() : 1;
    ProvisionalFit pf;
    pf.seed = seed;
    pf.values = values;
    pf.unavailable = fixedMissing;
    pf.coveredBeta1 = spec.beta1Max;
    std::vector<std::vector<corrosion::ConvergenceSample>> runs(n);
    // The model of curve k at measured time t for a beta1 of timeScale x the reference (on
    // tests the grain's, 2 x (half-grain + contact)).
    const auto modelAt = [&](std::size_t k, double t, double timeScale) {
        if (!spec.onTests()) return interpolateCurve(runs[k], t * timeScale);
        return grainAt(runs[k], fixed[k], t, timeScale);
    };
    for (std::size_t k = 0; k < n; ++k) {
        const Curve& measured = spec.onTests() ? spec.targets[k].measured : spec.measured;
        const double lastMeasured = *std::max_element(measured.time.begin(), measured.time.end());
        const RunSoFar run = runSoFar(kept.status(spec.trialRunIdentity(k, seed, values)));
        ProvisionalTarget t = describedTarget(spec.onTests() ? spec.targets[k].name : "scene", run);
        // A run that failed (its model lost its equilibrium) is scored up to its failure,
        // as one still running is, but its coverage is final: a larger beta1 would need the
        // model past the point where it has no equilibrium (docs/calibration.md,
        // "Provisional fits").
        if (run.failed && run.samples.empty() && pf.unavailable.empty())
            pf.unavailable = (spec.onTests() ? "test " + t.name + ": " : std::string()) +
                             "its run did not complete (" + run.message + ")";
        runs[k] = run.samples;
        t.coveredBeta1 = coveredAt(spec, run, lastMeasured);
        if (t.coveredBeta1 < pf.coveredBeta1) pf.coverageEndedByFailure = run.failed;
        pf.coveredBeta1 = std::min(pf.coveredBeta1, t.coveredBeta1);
        if (pf.unavailable.empty() && t.coveredBeta1 >= spec.beta1Min) {
            const auto alone = [&](double timeScale) {
                if (!spec.onTests()) return curveObjective(runs[k], timeScale, measured);
                return testObjective(spec, testResiduals(spec, k, runs[k], fixed[k], timeScale), k);
            };
            t.alone =
                minimiseOverBeta1Range(alone, spec.beta1Min, t.coveredBeta1, spec.beta1Reference);
            t.aloneAtCoverageEdge = atCoverageEdge(*t.alone, t.coveredBeta1, spec);
        }
        for (std::size_t i = 0; i < measured.time.size(); ++i) {
            ProvisionalPoint pt;
            pt.time = measured.time[i];
            pt.measured = measured.convergence[i];
            pt.coveredBeta1 = coveredAt(spec, run, measured.time[i]);
            if (pf.unavailable.empty() && pt.coveredBeta1 >= spec.beta1Min) {
                const auto miss = [&](double timeScale) {
                    return modelAt(k, measured.time[i], timeScale) - measured.convergence[i];
                };
                const Beta1Fit closest =
                    minimiseOverBeta1Range([&](double ts) { return std::abs(miss(ts)); },
                                           spec.beta1Min, pt.coveredBeta1, spec.beta1Reference);
                pt.closestBeta1 = closest.beta1;
                pt.missAtClosest = miss(closest.beta1 / spec.beta1Reference);
                if (askedBeta1 && *askedBeta1 <= pt.coveredBeta1)
                    pt.modelAtAsked = modelAt(k, pt.time, *askedBeta1 / spec.beta1Reference);
            }
            t.points.push_back(pt);
        }
        pf.targets.push_back(std::move(t));
    }
    if (pf.unavailable.empty() && pf.coveredBeta1 >= spec.beta1Min) {
        const auto joint = [&](double timeScale) {
            if (!spec.onTests()) return curveObjective(runs[0], timeScale, spec.measured);
            return testsObjective(spec, runs, fixed, timeScale);
        };
        pf.joint =
            minimiseOverBeta1Range(joint, spec.beta1Min, pf.coveredBeta1, spec.beta1Reference);
        pf.jointAtCoverageEdge = atCoverageEdge(*pf.joint, pf.coveredBeta1, spec);
        for (std::size_t k = 0; k < n; ++k)
            for (ProvisionalPoint& pt : pf.targets[k].points) {
                pt.modelAtJoint = modelAt(k, pt.time, pf.joint->beta1 / spec.beta1Reference);
                recordStateAt(pt, runs[k], pf.joint->beta1, spec.beta1Reference);
            }
    }
    // A fitted test's output times past or between its measurements (the paper's day 25,
    // where it reports contact points and broken bonds): read at the joint best where the
    // run reaches. A run stopped past its measurements covers only what it ran. The output
    // times are increasing (the parsers check), so these are in time order.
    for (std::size_t k = 0; k < n && spec.onTests(); ++k) {
        const Curve& measured = spec.targets[k].measured;
        for (double time : spec.targets[k].test.component(spec.fittedComponent).output.times) {
            if (!(time > 0.0) ||
                std::find(measured.time.begin(), measured.time.end(), time) != measured.time.end())
                continue;
            ProvisionalPoint pt;
            pt.time = time;
            pt.measured = std::numeric_limits<double>::quiet_NaN();
            pt.coveredBeta1 = beta1Reaching(spec, runs[k], time);
            if (pf.joint && pf.joint->beta1 <= pt.coveredBeta1) {
                pt.modelAtJoint = modelAt(k, time, pf.joint->beta1 / spec.beta1Reference);
                recordStateAt(pt, runs[k], pf.joint->beta1, spec.beta1Reference);
            }
            if (askedBeta1 && *askedBeta1 <= pt.coveredBeta1)
                pt.modelAtAsked = modelAt(k, time, *askedBeta1 / spec.beta1Reference);
            pf.targets[k].unmeasured.push_back(pt);
        }
    }
    // The predicted tests: their runs so far, read at the joint best and the asked beta1
    // wherever they already reach (the same time shift; nothing is scored).
    for (std::size_t k = n; k < fixed.size(); ++k) {
        const RunSoFar run = runSoFar(kept.status(spec.trialComponentIdentity(k, seed, values)));
        ProvisionalTarget t = describedTarget(spec.runTarget(k).name, run);
        for (double time : spec.runTarget(k).measured.time) {
            ProvisionalPoint pt;
            pt.time = time;
            pt.coveredBeta1 = coveredAt(spec, run, time);
            if (pf.unavailable.empty() && !run.samples.empty() && !fixed[k].empty()) {
                const auto at = [&](double beta1) -> std::optional<double> {
                    if (!(beta1 <= pt.coveredBeta1)) return std::nullopt;
                    return grainAt(run.samples, fixed[k], time, beta1 / spec.beta1Reference);
                };
                if (pf.joint) pt.modelAtJoint = at(pf.joint->beta1);
                if (pt.modelAtJoint)
                    recordStateAt(pt, run.samples, pf.joint->beta1, spec.beta1Reference);
                if (askedBeta1) pt.modelAtAsked = at(*askedBeta1);
            }
            t.points.push_back(pt);
        }
        t.coveredBeta1 = t.points.empty() ? 0.0 : t.points.back().coveredBeta1;
        pf.predictions.push_back(std::move(t));
    }
    return pf;
}

}  // namespace

std::vector<ProvisionalFit> provisionalFits(const CalibrationSpec& spec,
                                            std::optional<double> askedBeta1) {
    if (askedBeta1 && !(*askedBeta1 >= spec.beta1Min && *askedBeta1 <= spec.beta1Max))
        throw ScenarioError(spec.file.string() + ": beta1: the asked beta1 " +
                            formatNumber(*askedBeta1) + " m/s lies outside the bounds [" +
                            formatNumber(spec.beta1Min) + ", " + formatNumber(spec.beta1Max) +
                            "] m/s");
    if (!spec.beta1Fitted || spec.beta1Min == spec.beta1Max)
        throw ScenarioError(spec.file.string() +
                            ": beta1: a provisional fit needs a fitted range (the time shift is "
                            "what scores a run part-way)");
    if (!spec.plansRuns())
        throw ScenarioError(spec.file.string() +
                            ": optimizer: a provisional fit reads planned runs (a grid, or beta1 "
                            "only); an optimiser's trial is scored once all its runs have "
                            "completed");
    const KeptRuns kept = spec.keptRuns();
    std::vector<std::vector<corrosion::ConvergenceSample>> fixed(
        spec.onTests() ? spec.runTargetCount() : 1);
    std::string fixedMissing;
    for (std::size_t k = 0; k < fixed.size() && spec.onTests(); ++k) {
        const std::optional<KeptRun> f = kept.find(spec.fixedComponentIdentity(k));
        // A prediction's fixed component not yet run leaves that prediction empty (fixed[k]
        // stays empty), not the fit.
        if ((!f || !f->completed) && spec.isPrediction(k)) continue;
        if (!f || !f->completed) {
            fixedMissing =
                std::string("the fixed ") +
                (spec.fittedComponent == GrainComponent::Contact ? "half-grain" : "contact") +
                " of test " + spec.runTarget(k).name + " has not completed";
            break;
        }
        fixed[k] = f->samples;
    }
    std::vector<ProvisionalFit> out;
    for (std::uint64_t seed : spec.seeds)
        for (const std::vector<double>& values : gridPoints(spec))
            out.push_back(
                provisionalFitAt(spec, kept, fixed, fixedMissing, seed, values, askedBeta1));
    return out;
}

std::vector<PlannedRun> fixedComponentRuns(const CalibrationSpec& spec, const fs::path& outDir) {
    std::vector<PlannedRun> out;
    if (!spec.onTests()) return out;
    const char* what = spec.fittedComponent == GrainComponent::Contact ? "half-grain" : "contact";
    // Targets whose fixed component is the same run share it (Tests B, C and E share one
    // half-grain at 2.4 N): the same identity, as in the store, so that a test's own seed or
    // clock kind makes its component a run of its own.
    for (std::size_t k = 0; k < spec.runTargetCount(); ++k) {
        const std::string identity = spec.fixedComponentIdentity(k);
        if (std::any_of(out.begin(), out.end(),
                        [&](const PlannedRun& r) { return r.identity == identity; }))
            continue;
        PlannedRun r;
        r.label = std::string("fixed ") + what + " of test " + spec.runTarget(k).name;
        r.identity = identity;
        r.scene = spec.fixedComponent(k);
        if (!outDir.empty()) r.outputs = outDir / ("fixed-" + spec.runTarget(k).name);
        out.push_back(std::move(r));
    }
    return out;
}

KeptRun runPlanned(const PlannedRun& p, const KeptRuns& kept, const RunHooks& hooks) {
    // A kept run has only its curve: the full outputs come with a run of its own.
    const auto writeOutputs = [&](const RunResult& run) {
        if (!p.outputs.empty() && run.clock.completed) writeRunOutputs(p.scene, run, p.outputs);
    };
    if (kept.enabled()) return kept.run(p.scene, p.identity, hooks, writeOutputs);
    const RunResult run = runScene(p.scene);  // no store: nothing to checkpoint into
    writeOutputs(run);
    KeptRun curve;
    curve.completed = run.clock.completed;
    curve.message = run.clock.message;
    curve.samples = run.clock.samples;
    curve.wallSeconds = run.clock.wallSeconds;
    return curve;
}

FixedCurves runFixedComponents(const CalibrationSpec& spec, int threads, const fs::path& outDir,
                               const KeptRuns& kept, const RunHooks& hooks) {
    FixedCurves out;
    if (!spec.onTests()) return out;
    const auto t0 = std::chrono::steady_clock::now();
    out.samples.resize(spec.runTargetCount());
    for (PlannedRun p : fixedComponentRuns(spec, outDir)) {
        if (threads > 0) p.scene.threads = threads;
        if (kept.find(p.identity))
            logger()->info("calibrate: the {} ({}), kept in {}", p.label, p.scene.file.string(),
                           kept.runDir(p.identity).string());
        else
            logger()->info("calibrate: the {} ({}), run once", p.label, p.scene.file.string());
        KeptRun curve = runPlanned(p, kept, hooks);
        if (!curve.completed)
            throw ScenarioError(spec.file.string() + ": tests: the " + p.label + " (" +
                                p.scene.file.string() + ") did not complete: " + curve.message);
        for (std::size_t k = 0; k < spec.runTargetCount(); ++k)
            if (spec.fixedComponentIdentity(k) == p.identity) out.samples[k] = curve.samples;
    }
    out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

namespace {

/// Mean (NaN of none) and sample standard deviation (0 of fewer than two) over the seeds.
std::pair<double, double> meanAndSpread(const std::vector<double>& v) {
    if (v.empty()) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
    double mean = 0.0, ss = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    return {mean, v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0};
}

}  // namespace

CalibrationResult summarizeCalibration(const CalibrationSpec& spec, std::vector<SeedFit> fits) {
    CalibrationResult out;
    // In spec.seeds order, whatever order the ranks returned them in.
    for (std::uint64_t seed : spec.seeds)
        for (SeedFit& f : fits)
            if (f.seed == seed) out.fits.push_back(std::move(f));
    for (const CalibrationParameter& p : spec.parameters) {
        out.names.push_back(p.key);
        out.log10.push_back(p.logScale);
    }
    if (spec.beta1Fitted) {
        out.names.push_back("corrosion.beta1");
        out.log10.push_back(true);
    }
    for (std::size_t k = 0; k < out.names.size(); ++k) {
        std::vector<double> v;
        for (const SeedFit& f : out.fits) {
            if (!std::isfinite(f.beta1)) continue;  // no completed run
            const double x = k < spec.parameters.size() ? f.values[k] : f.beta1;
            v.push_back(out.log10[k] ? std::log10(x) : x);
        }
        const auto [mean, spread] = meanAndSpread(v);
        out.mean.push_back(mean);
        out.spread.push_back(spread);
    }
    if (spec.method == OptimizerMethod::Grid && !spec.parameters.empty() && !out.fits.empty()) {
        // Every seed ran every point (the grid's runs are planned up front); a point a seed did
        // not complete cannot be compared with the others, so it is not a candidate.
        std::vector<std::vector<double>> points;
        for (const Evaluation& e : out.fits.front().evaluations)
            if (std::find(points.begin(), points.end(), e.values) == points.end())
                points.push_back(e.values);
        for (const std::vector<double>& point : points) {
            CalibrationResult::GridPoint g;
            g.values = point;
            bool everySeed = true;
            for (const SeedFit& f : out.fits) {
                const auto e = std::find_if(
                    f.evaluations.begin(), f.evaluations.end(), [&](const Evaluation& x) {
                        return x.values == point && x.completed && std::isfinite(x.beta1);
                    });
                if (e == f.evaluations.end()) {
                    everySeed = false;
                    break;
                }
                g.meanObjective += e->objective / static_cast<double>(out.fits.size());
                g.beta1.push_back(e->beta1);
            }
            if (!everySeed) continue;
            std::vector<double> logs;
            for (double b : g.beta1) logs.push_back(std::log10(b));
            std::tie(g.beta1MeanLog10, g.beta1SpreadLog10) = meanAndSpread(logs);
            if (!out.gridJoint || g.meanObjective < out.gridJoint->meanObjective)
                out.gridJoint = std::move(g);
        }
    }
    for (std::size_t k = 0; k < spec.predictions.size(); ++k) {
        const std::size_t times = spec.predictions[k].measured.time.size();
        std::vector<double> mean(times), spread(times);
        for (std::size_t i = 0; i < times; ++i) {
            std::vector<double> v;
            for (const SeedFit& f : out.fits)
                if (k < f.predictions.size() && i < f.predictions[k].grain.size())
                    v.push_back(f.predictions[k].grain[i]);
            std::tie(mean[i], spread[i]) = meanAndSpread(v);
        }
        out.predictionMean.push_back(std::move(mean));
        out.predictionSpread.push_back(std::move(spread));
    }
    return out;
}

namespace {

nlohmann::json number(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json fitJson(const SeedFit& f) {
    nlohmann::json j;
    j["seed"] = f.seed;
    j["values"] = f.values;
    j["beta1"] = number(f.beta1);
    j["objective"] = f.objective;
    j["result"] = f.result;
    nlohmann::json targets = nlohmann::json::array();
    for (const TargetFit& t : f.targets)
        targets.push_back({{"name", t.name},
                           {"objective", t.objective},
                           {"fitted_time", t.fitted.time},
                           {"fitted_convergence", t.fitted.convergence},
                           {"residuals", t.residuals}});
    j["targets"] = targets;
    nlohmann::json predictions = nlohmann::json::array();
    for (const TargetPrediction& p : f.predictions)
        predictions.push_back({{"name", p.name},
                               {"time", p.time},
                               {"grain", p.grain},
                               {"completed", p.completed},
                               {"message", p.message}});
    j["predictions"] = predictions;
    nlohmann::json ev = nlohmann::json::array();
    for (const Evaluation& e : f.evaluations)
        ev.push_back({{"index", e.index},
                      {"values", e.values},
                      {"beta1", number(e.beta1)},
                      {"objective", e.objective},
                      {"completed", e.completed},
                      {"wall", e.wallSeconds},
                      {"message", e.message}});
    j["evaluations"] = ev;
    return j;
}

double numberOf(const nlohmann::json& j) {
    return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

}  // namespace

std::string provisionalFitsJson(const CalibrationSpec& spec,
                                const std::vector<ProvisionalFit>& fits) {
    const auto reading = [](const ProvisionalPoint& p) {
        nlohmann::json j = {{"day", p.time / 86400.0},
                            {"measured_m", number(p.measured)},
                            {"covered_beta1_m_per_s", p.coveredBeta1}};
        if (p.modelAtJoint) j["grain_m"] = *p.modelAtJoint;
        if (p.contactsAtJoint) j["contact_points"] = *p.contactsAtJoint;
        if (p.failuresAtJoint) j["failures"] = *p.failuresAtJoint;
        if (p.failuresByCauseAtJoint) {
            nlohmann::json by = nlohmann::json::object();
            for (std::size_t c = 0; c < p.failuresByCauseAtJoint->size(); ++c)
                by[std::string(engine::toString(static_cast<engine::FailureCause>(c)))] =
                    (*p.failuresByCauseAtJoint)[c];
            j["failures_by_cause"] = by;
        }
        if (p.contactsAtJoint) j["sample_day"] = p.stateTime / 86400.0;
        return j;
    };
    const auto target = [&](const ProvisionalTarget& t) {
        nlohmann::json j = {{"reached_run_s", t.reachedTime}};
        if (t.contactsAtStart) j["contact_points_start"] = *t.contactsAtStart;
        if (!t.endedBecause.empty()) j["ended_because"] = t.endedBecause;
        std::vector<ProvisionalPoint> all = t.points;
        all.insert(all.end(), t.unmeasured.begin(), t.unmeasured.end());
        std::sort(all.begin(), all.end(), [](const ProvisionalPoint& a, const ProvisionalPoint& b) {
            return a.time < b.time;
        });
        nlohmann::json days = nlohmann::json::array();
        for (const ProvisionalPoint& p : all) days.push_back(reading(p));
        j["days"] = days;
        return j;
    };
    nlohmann::json out = nlohmann::json::array();
    for (const ProvisionalFit& f : fits) {
        nlohmann::json j = {{"seed", f.seed}};
        if (!f.values.empty()) {
            nlohmann::json point = nlohmann::json::object();
            for (std::size_t p = 0; p < f.values.size() && p < spec.parameters.size(); ++p)
                point[spec.parameters[p].key] = f.values[p];
            j["grid_point"] = point;
        }
        if (f.joint) {
            j["beta1_m_per_s"] = f.joint->beta1;
            j["objective"] = f.joint->objective;
        }
        if (!f.unavailable.empty()) j["unavailable"] = f.unavailable;
        nlohmann::json tests = nlohmann::json::object(), predictions = nlohmann::json::object();
        for (const ProvisionalTarget& t : f.targets) tests[t.name] = target(t);
        for (const ProvisionalTarget& t : f.predictions) predictions[t.name] = target(t);
        j["tests"] = tests;
        j["predictions"] = predictions;
        out.push_back(j);
    }
    return nlohmann::json(
               {{"what",
                 "at each seed's (and grid point's) joint best beta1: grain convergence and the "
                 "fitted component's contact points and failures by cause "
                 "(the paper's Figs. 11 and 12)"},
                {"seeds", out}})
        .dump(2);
}

std::string encodeSeedFit(const SeedFit& fit) {
    return fitJson(fit).dump();
}

SeedFit decodeSeedFit(const std::string& record) {
    try {
        const nlohmann::json j = nlohmann::json::parse(record);
        SeedFit f;
        f.seed = j.at("seed").get<std::uint64_t>();
        f.values = j.at("values").get<std::vector<double>>();
        f.beta1 = numberOf(j.at("beta1"));
        f.objective = j.at("objective").get<double>();
        f.result = j.at("result").get<std::string>();
        for (const auto& t : j.at("targets")) {
            TargetFit tf;
            tf.name = t.at("name").get<std::string>();
            tf.objective = t.at("objective").get<double>();
            tf.fitted.time = t.at("fitted_time").get<std::vector<double>>();
            tf.fitted.convergence = t.at("fitted_convergence").get<std::vector<double>>();
            tf.residuals = t.at("residuals").get<std::vector<double>>();
            f.targets.push_back(std::move(tf));
        }
        for (const auto& p : j.at("predictions")) {
            TargetPrediction tp;
            tp.name = p.at("name").get<std::string>();
            tp.time = p.at("time").get<std::vector<double>>();
            tp.grain = p.at("grain").get<std::vector<double>>();
            tp.completed = p.at("completed").get<bool>();
            tp.message = p.at("message").get<std::string>();
            f.predictions.push_back(std::move(tp));
        }
        for (const auto& e : j.at("evaluations")) {
            Evaluation ev;
            ev.seed = f.seed;
            ev.index = e.at("index").get<int>();
            ev.values = e.at("values").get<std::vector<double>>();
            ev.beta1 = numberOf(e.at("beta1"));
            ev.objective = e.at("objective").get<double>();
            ev.completed = e.at("completed").get<bool>();
            ev.wallSeconds = e.at("wall").get<double>();
            ev.message = e.at("message").get<std::string>();
            f.evaluations.push_back(ev);
        }
        return f;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("calibration fit record: ") + e.what());
    }
}

void writeCalibrationOutputs(const CalibrationSpec& spec, const CalibrationResult& result,
                             const fs::path& dir) {
    fs::create_directories(dir);
    nlohmann::json j;
    j["calibration_file"] = spec.file.string();
    j["scene_file"] = spec.base.file.string();
    j["objective"] = "rms over the measured points of (model - measured) / max |measured|";
    j["beta1_reference_m_per_s"] = spec.beta1Reference;
    j["beta1_fitted"] = spec.beta1Fitted;
    j["optimizer"] = spec.method == OptimizerMethod::NelderMead ? "nelder-mead"
                     : spec.method == OptimizerMethod::Grid     ? "grid"
                                                                : "bobyqa";
    j["seeds"] = spec.seeds;
    nlohmann::json est = nlohmann::json::object();
    for (std::size_t k = 0; k < result.names.size(); ++k) {
        nlohmann::json e;
        if (result.log10[k]) {
            e["value"] = number(std::pow(10.0, result.mean[k]));
            e["mean_log10"] = number(result.mean[k]);
            e["spread_log10"] = number(result.spread[k]);
            e["factor"] = number(std::pow(10.0, result.spread[k]));
        } else {
            e["value"] = number(result.mean[k]);
            e["spread"] = number(result.spread[k]);
        }
        e["uncertainty"] = "sample standard deviation of the per-seed fits";
        est[result.names[k]] = e;
    }
    j["estimate"] = est;
    if (result.gridJoint) {
        const CalibrationResult::GridPoint& g = *result.gridJoint;
        nlohmann::json vals = nlohmann::json::object();
        for (std::size_t k = 0; k < spec.parameters.size() && k < g.values.size(); ++k)
            vals[spec.parameters[k].key] = g.values[k];
        j["grid_joint"] = {
            {"values", vals},
            {"mean_objective", g.meanObjective},
            {"beta1",
             {{"value", std::pow(10.0, g.beta1MeanLog10)},
              {"factor", std::pow(10.0, g.beta1SpreadLog10)},
              {"per_seed", g.beta1}}},
            {"meaning",
             "the grid point with the lowest objective averaged over the seeds, and each seed's "
             "best beta1 there"}};
    }
    nlohmann::json fits = nlohmann::json::array();
    for (const SeedFit& f : result.fits) {
        nlohmann::json fj;
        fj["seed"] = f.seed;
        nlohmann::json vals = nlohmann::json::object();
        for (std::size_t k = 0; k < spec.parameters.size() && k < f.values.size(); ++k)
            vals[spec.parameters[k].key] = f.values[k];
        if (spec.beta1Fitted) vals["corrosion.beta1"] = number(f.beta1);
        fj["values"] = vals;
        fj["objective"] = f.objective;
        fj["evaluations"] = f.evaluations.size();
        fj["result"] = f.result;
        if (spec.onTests()) {
            nlohmann::json per = nlohmann::json::object();
            for (const TargetFit& t : f.targets)
                per[t.name] = {{"objective", t.objective}, {"residuals_m", t.residuals}};
            fj["tests"] = per;
            nlohmann::json pred = nlohmann::json::object();
            for (const TargetPrediction& p : f.predictions)
                pred[p.name] = {{"time_s", p.time},
                                {"grain_m", p.grain},
                                {"completed", p.completed},
                                {"message", p.message}};
            if (!f.predictions.empty()) fj["predictions"] = pred;
        } else if (!f.targets.empty()) {
            fj["residuals_m"] = f.targets.front().residuals;
        }
        fits.push_back(fj);
    }
    j["fits"] = fits;
    if (!spec.predictions.empty()) {
        // The predicted tests at every seed's fitted beta1: mean and spread over the seeds.
        nlohmann::json pred = nlohmann::json::object();
        for (std::size_t k = 0; k < spec.predictions.size(); ++k) {
            nlohmann::json mean = nlohmann::json::array(), spread = nlohmann::json::array();
            for (std::size_t i = 0; i < spec.predictions[k].measured.time.size(); ++i) {
                mean.push_back(number(result.predictionMean.at(k).at(i)));
                spread.push_back(number(result.predictionSpread.at(k).at(i)));
            }
            pred[spec.predictions[k].name] = {
                {"time_s", spec.predictions[k].measured.time},
                {"grain_mean_m", mean},
                {"grain_spread_m", spread},
                {"spread", "sample standard deviation over the seeds' fits and runs"}};
        }
        j["predictions"] = pred;
    }
    // The measured curves: the scene's, or one per test.
    std::vector<std::pair<std::string, const Curve*>> measured;
    if (spec.onTests())
        for (const CalibrationTarget& t : spec.targets) measured.emplace_back(t.name, &t.measured);
    else
        measured.emplace_back("scene", &spec.measured);
    if (spec.onTests()) {
        nlohmann::json per = nlohmann::json::object();
        for (const auto& [name, curve] : measured)
            per[name] = {{"time_s", curve->time}, {"convergence_m", curve->convergence}};
        j["measured"] = per;
        j["composition"] = "grain = 2 x (half-grain + contact)";
    } else {
        j["measured"] = {{"time_s", spec.measured.time},
                         {"convergence_m", spec.measured.convergence}};
    }
    writeAtomically(dir / "calibration.json", j.dump(2) + "\n");

    std::vector<Evaluation> all;
    for (const SeedFit& f : result.fits)
        all.insert(all.end(), f.evaluations.begin(), f.evaluations.end());
    writeAtomically(dir / "evaluations.csv", evaluationsCsv(spec, all));

    std::ostringstream m;
    m << "time_s,convergence_m,target\n";
    for (const auto& [name, curve] : measured)
        for (std::size_t i = 0; i < curve->time.size(); ++i)
            m << formatNumber(curve->time[i]) << "," << formatNumber(curve->convergence[i]) << ","
              << csvCell(name) << "\n";
    writeAtomically(dir / "measured.csv", m.str());

    // gnuplot data blocks (two blank lines apart: `index k`), per seed then per target: block
    // seed_index x targets + target_index.
    std::ostringstream c;
    for (const SeedFit& f : result.fits) {
        for (std::size_t k = 0; k < measured.size(); ++k) {
            c << "# seed " << f.seed << " " << measured[k].first << ": time_s,convergence_m\n";
            const Curve* fitted = k < f.targets.size() ? &f.targets[k].fitted : nullptr;
            if (fitted)
                for (std::size_t i = 0; i < fitted->time.size(); ++i)
                    c << formatNumber(fitted->time[i]) << ","
                      << formatNumber(fitted->convergence[i]) << "\n";
            if (!fitted || fitted->time.empty()) c << "nan,nan\n";  // keeps the block's index
            c << "\n\n";
        }
    }
    writeAtomically(dir / "fitted_curves.dat", c.str());
}

}  // namespace agedem::scene
