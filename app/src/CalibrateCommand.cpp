// `agedem calibrate CALIBRATION.toml [--out DIR]` (Commands.hpp; docs/calibration.md). With an
// optimiser every rank fits its round-robin share of the seeds (one fit per seed, seeds at once
// to fill its cores) and writes DIR/seed-N.json for each; a grid's runs are independent, so
// every rank runs its share of all of them and rank 0 fits from the kept runs (DIR/runs,
// KeptRuns.hpp). Rank 0 gathers the fits and writes calibration.json, evaluations.csv, the
// curves and the picture.
#include "ExitCodes.hpp"
#include "Ranks.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/app/Plot.hpp>
#include <agedem/engine/Events.hpp>
#include <agedem/scene/Calibration.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/Sweep.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <mutex>
#include <sstream>

namespace agedem::app {

namespace {
void printStatus(const scene::CalibrationSpec& spec, const std::filesystem::path& file,
                 std::optional<double> askedBeta1);
}  // namespace

int calibrateCommand(const std::filesystem::path& file, const std::string& outOverride,
                     std::optional<double> cover) {
    Ranks ranks;
    return exitCodeOf(file.string(), [&] {
        scene::CalibrationSpec spec = scene::parseCalibrationFile(file);
        if (!outOverride.empty()) spec.outDir = outOverride;
        const scene::KeptRuns kept = spec.keptRuns();
        // Checked before anything is written or run, so that a bad --cover is one line.
        if (cover) {
            if (!spec.readsRunsPartWay() || !kept.enabled())
                throw scene::ScenarioError(
                    file.string() +
                    ": --cover: stops the runs of a calibration that fits beta1 by the time "
                    "shift on planned, kept runs (beta1 only, or a grid); this one " +
                    (kept.enabled() ? "uses an optimiser or does not fit beta1"
                                    : "keeps no runs (keep_runs = false)"));
            if (!(*cover >= spec.beta1Min && *cover <= spec.beta1Max))
                throw scene::ScenarioError(file.string() +
                                           ": --cover: " + scene::formatNumber(*cover) +
                                           " m/s lies outside the calibration's beta1 bounds [" +
                                           scene::formatNumber(spec.beta1Min) + ", " +
                                           scene::formatNumber(spec.beta1Max) + "] m/s");
        }
        std::filesystem::create_directories(spec.outDir);
        std::vector<std::string> all;
        scene::FixedCurves fixed;
        // Without a store (keep_runs = false) the fit could not read the planned runs back:
        // each rank then fits its seeds as with an optimiser.
        std::vector<scene::PlannedRun> planned =
            kept.enabled() ? scene::plannedRuns(spec) : std::vector<scene::PlannedRun>{};
        if (!planned.empty()) {
            // A grid's runs (or a beta1-only fit's) do not depend on each other, nor on the
            // fixed components (the trials need their curves only to be scored): spread them
            // all over the ranks and cores, the fixed components first, keep each, then fit
            // every seed on rank 0 from the kept runs.
            // The rank that runs a fixed component writes its outputs (OUT/fixed-NAME).
            std::vector<scene::PlannedRun> fixedRuns = scene::fixedComponentRuns(spec, spec.outDir);
            planned.insert(planned.begin(), std::make_move_iterator(fixedRuns.begin()),
                           std::make_move_iterator(fixedRuns.end()));
            const std::vector<std::size_t> mine =
                scene::variantsOfRank(planned.size(), ranks.rank(), ranks.size());
            const CoreSplit split =
                splitCores(ranks.cores(), mine.size(), spec.concurrent, spec.threadsPerRun);
            std::mutex printing;
            const std::vector<std::string> runs =
                runConcurrently(mine.size(), split.concurrent, [&](std::size_t k) {
                    scene::PlannedRun p = planned[mine[k]];
                    if (split.threads > 0) p.scene.threads = split.threads;
                    // A line per run every few minutes: a paper-scale trial takes hours.
                    scene::RunHooks hooks;
                    auto last = std::chrono::steady_clock::now();
                    hooks.progress = [&, last](const corrosion::ClockProgress& c) mutable {
                        const auto now = std::chrono::steady_clock::now();
                        if (now - last < std::chrono::minutes(5)) return;
                        last = now;
                        const std::lock_guard<std::mutex> lock(printing);
                        std::cout << "agedem: calibrate: " << p.label << ": day "
                                  << c.time / 86400.0 << " of " << c.endTime / 86400.0 << ", "
                                  << c.failures << " failures, convergence " << c.convergence * 1e9
                                  << " nm";
                        // A trial ends at its stop as well as at its end time.
                        if (c.stopConvergence > 0.0)
                            std::cout << " (stop " << c.stopConvergence * 1e9 << " nm)";
                        std::cout << ", " << c.wallSeconds << " s\n" << std::flush;
                    };
                    if (cover) hooks.pauseAfterSample = scene::pauseToCover(spec, p, *cover);
                    const scene::KeptRun run = scene::runPlanned(p, kept, hooks);
                    std::ostringstream line;
                    line << "agedem: calibrate: " << p.label << ": "
                         << (run.completed
                                 ? "completed"
                                 : (run.paused ? "covers --cover, paused" : "did not complete"))
                         << " (" << (run.source == scene::KeptRun::Source::Kept ? "kept, " : "")
                         << (run.source == scene::KeptRun::Source::Resumed ? "resumed, " : "")
                         << (run.source == scene::KeptRun::Source::AtCheckpoint
                                 ? "at its checkpoint, "
                                 : "")
                         << run.wallSeconds << " s)\n";
                    {
                        const std::lock_guard<std::mutex> lock(printing);
                        std::cout << line.str() << std::flush;
                    }
                    return scene::encodeKeptRun(p.identity, run);
                });
            const std::vector<std::string> gathered = ranks.gather(runs);
            if (!ranks.root()) return 0;
            // Another machine's runs are in its own directory: keep them here too (a paused
            // run is not kept: its checkpoint stays where it ran).
            bool paused = false;
            for (const std::string& r : gathered) {
                auto [identity, run] = scene::decodeKeptRun(r);
                paused = paused || run.paused;
                if (!kept.find(identity)) kept.keep(identity, run);
            }
            // Runs left at their checkpoints cannot be fitted over the whole bounds: what they
            // determine is the provisional fit up to the beta1 covered, as --status reads it.
            if (paused) {
                printStatus(spec, file, std::nullopt);
                std::cout << "agedem: calibrate: the runs cover beta1 up to "
                          << scene::formatNumber(*cover)
                          << " m/s and wait at their checkpoints; the same command with a "
                             "larger --cover, or without it, goes on from there\n";
                return 0;
            }
            // Every fixed component is kept now: this reads their curves (and throws, naming
            // it, if one did not complete).
            fixed = scene::runFixedComponents(spec, 1, {}, kept);
            for (const std::uint64_t seed : spec.seeds) {
                all.push_back(scene::encodeSeedFit(scene::fitSeed(spec, seed, 1, fixed, kept)));
                scene::writeAtomically(spec.outDir / ("seed-" + std::to_string(seed) + ".json"),
                                       all.back() + "\n");
            }
        } else {
            const std::vector<std::size_t> mine =
                scene::variantsOfRank(spec.seeds.size(), ranks.rank(), ranks.size());
            const CoreSplit split =
                splitCores(ranks.cores(), mine.size(), spec.concurrent, spec.threadsPerRun);
            // On grain tests the component that is not fitted runs once, before the fits, with
            // every core of this rank (each rank runs it: the curves are identical, so no
            // message is needed; only rank 0 writes its outputs).
            fixed = scene::runFixedComponents(spec, std::max(1, ranks.cores()),
                                              ranks.root() ? spec.outDir : std::filesystem::path{},
                                              kept);
            if (spec.onTests() && ranks.root())
                std::cout << "agedem: calibrate: fixed components in " << fixed.wallSeconds
                          << " s\n";
            const std::vector<std::string> records =
                runConcurrently(mine.size(), split.concurrent, [&](std::size_t k) {
                    const std::uint64_t seed = spec.seeds[mine[k]];
                    const std::string record = scene::encodeSeedFit(
                        scene::fitSeed(spec, seed, split.threads, fixed, kept));
                    scene::writeAtomically(spec.outDir / ("seed-" + std::to_string(seed) + ".json"),
                                           record + "\n");
                    return record;
                });
            all = ranks.gather(records);
        }
        if (!ranks.root()) return 0;
        std::vector<scene::SeedFit> fits;
        for (const std::string& r : all) fits.push_back(scene::decodeSeedFit(r));
        const scene::CalibrationResult result = scene::summarizeCalibration(spec, std::move(fits));
        scene::writeCalibrationOutputs(spec, result, spec.outDir);
        // A fit of beta1 by the time shift on planned runs, on tests: its runs are read again at
        // each point's joint best, which is then that point's fit, for the counts that
        // calibration.json does not carry (the paper's Figs. 11, 12).
        if (spec.onTests() && spec.readsRunsPartWay() && spec.keptRuns().enabled()) {
            scene::writeAtomically(
                spec.outDir / "figures.json",
                scene::provisionalFitsJson(spec, scene::provisionalFits(spec)) + "\n");
            std::cout << "agedem: calibrate: contact points and failures by cause at the fit in "
                      << (spec.outDir / "figures.json").string() << "\n";
        }
        std::vector<std::uint64_t> seeds;
        for (const scene::SeedFit& f : result.fits) seeds.push_back(f.seed);
        std::vector<std::string> targets;
        for (const scene::CalibrationTarget& t : spec.targets) targets.push_back(t.name);
        plotCalibration(spec.outDir, seeds, targets);
        int failed = 0;
        for (const scene::SeedFit& f : result.fits) {
            std::cout << "agedem: calibrate: seed " << f.seed << ": objective " << f.objective
                      << " after " << f.evaluations.size() << " runs (" << f.result << ")";
            for (std::size_t k = 0; k < spec.parameters.size() && k < f.values.size(); ++k)
                std::cout << ", " << spec.parameters[k].key << " = " << f.values[k];
            if (spec.beta1Fitted) std::cout << ", corrosion.beta1 = " << f.beta1 << " m/s";
            if (spec.onTests())
                for (const scene::TargetFit& t : f.targets)
                    std::cout << ", test " << t.name << " objective " << t.objective;
            std::cout << "\n";
            failed += std::isfinite(f.beta1) ? 0 : 1;
        }
        for (std::size_t k = 0; k < result.names.size(); ++k) {
            std::cout << "agedem: calibrate: " << result.names[k] << " = ";
            if (result.log10[k])
                std::cout << std::pow(10.0, result.mean[k]) << " (x/ "
                          << std::pow(10.0, result.spread[k]) << ")";
            else
                std::cout << result.mean[k] << " +- " << result.spread[k];
            std::cout << " over " << result.fits.size() << " seed(s)\n";
        }
        if (result.gridJoint) {
            const scene::CalibrationResult::GridPoint& g = *result.gridJoint;
            std::cout << "agedem: calibrate: the grid point best on average over the seeds:";
            for (std::size_t k = 0; k < spec.parameters.size() && k < g.values.size(); ++k)
                std::cout << (k ? ", " : " ") << spec.parameters[k].key << " = " << g.values[k];
            std::cout << " (mean objective " << g.meanObjective
                      << "), corrosion.beta1 = " << std::pow(10.0, g.beta1MeanLog10) << " (x/ "
                      << std::pow(10.0, g.beta1SpreadLog10) << ")\n";
        }
        // The predicted tests at the fitted beta1 (mean +- spread over the seeds).
        for (std::size_t k = 0; k < spec.predictions.size(); ++k) {
            std::cout << "agedem: calibrate: prediction of test " << spec.predictions[k].name
                      << ", grain convergence:";
            const std::vector<double>& times = spec.predictions[k].measured.time;
            for (std::size_t i = 0; i < times.size(); ++i) {
                std::cout << (i ? "," : "") << " day " << times[i] / 86400.0 << " ";
                // NaN: no seed's run reached this time at its fitted beta1 (they failed first).
                if (std::isnan(result.predictionMean[k][i]))
                    std::cout << "not reached";
                else
                    std::cout << result.predictionMean[k][i] * 1e9 << " +- "
                              << result.predictionSpread[k][i] * 1e9 << " nm";
            }
            std::cout << "\n";
            for (const scene::SeedFit& f : result.fits)
                if (k < f.predictions.size() && !f.predictions[k].completed)
                    std::cout << "agedem: calibrate: prediction of test "
                              << spec.predictions[k].name << ", seed " << f.seed
                              << ": its run did not complete, read up to where it reached ("
                              << f.predictions[k].message << ")\n";
        }
        std::cout << "agedem: calibrate: outputs in " << spec.outDir.string() << " ("
                  << ranks.size() << (ranks.size() == 1 ? " process" : " MPI ranks") << ")\n";
        if (failed)
            std::cerr << "agedem: calibrate: " << failed << " seed(s) without a completed run\n";
        return failed ? 1 : 0;
    });
}

namespace {

/// "1.2e-12 m/s, objective 0.05", flagged when the best lies where the scored range was cut
/// short by a run still under way.
std::string provisionalBest(const scene::Beta1Fit& fit, bool atEdge, bool edgeIsFailure = false) {
    std::ostringstream os;
    os << "best beta1 " << fit.beta1 << " m/s";
    if (atEdge && edgeIsFailure)
        os << " (at the top of the range: above it a run fails before its last measured day)";
    else if (atEdge)
        os << " (at the top of the scored range: may be larger)";
    os << ", objective " << fit.objective;
    return os.str();
}

/// A point read at the joint best (with the fitted component's contact points, from the start,
/// and failures there: the paper's Fig. 11 counts) and at the asked beta1. `what` names the
/// value ("model", "grain").
std::string readings(const scene::ProvisionalTarget& t, const scene::ProvisionalPoint& p,
                     const scene::ProvisionalFit& f, std::optional<double> asked,
                     const char* what) {
    std::ostringstream os;
    if (p.modelAtJoint) {
        os << "; " << what << " at the joint best " << *p.modelAtJoint * 1e9 << " nm";
        if (t.contactsAtStart && p.contactsAtJoint && p.failuresAtJoint) {
            os << " (fitted component at its sample of day " << p.stateTime / 86400.0
               << ": contact points " << *t.contactsAtStart << " -> " << *p.contactsAtJoint << ", "
               << *p.failuresAtJoint << " failures";
            if (p.failuresByCauseAtJoint) {
                const char* sep = ": ";
                for (std::size_t c = 0; c < p.failuresByCauseAtJoint->size(); ++c, sep = ", ")
                    os << sep << (*p.failuresByCauseAtJoint)[c] << " "
                       << engine::toString(static_cast<engine::FailureCause>(c));
            }
            os << ")";
        }
    } else if (f.joint) {
        os << "; the joint best not yet covered";
    }
    if (p.modelAtAsked)
        os << "; " << what << " at " << *asked << " m/s " << *p.modelAtAsked * 1e9 << " nm";
    else if (asked)
        os << "; " << *asked << " m/s not yet covered";
    return os.str();
}

/// What the runs so far already say (docs/calibration.md, "Provisional fits").
void printProvisionalFit(const scene::ProvisionalFit& f, const scene::CalibrationSpec& spec,
                         std::optional<double> asked) {
    std::cout << "agedem: calibrate: provisional fit of seed " << f.seed
              << (f.values.empty() ? "" : " at " + scene::gridPointLabel(spec, f.values))
              << " from the runs so far (beta1 in [" << spec.beta1Min << ", " << spec.beta1Max
              << "] m/s):\n";
    for (const scene::ProvisionalTarget& t : f.targets) {
        std::ostringstream line;
        line << "  " << (spec.onTests() ? "test " + t.name : t.name) << ": ";
        if (t.coveredBeta1 >= spec.beta1Max)
            line << "every beta1 scored";
        else if (t.reachedTime <= 0.0)
            line << "no sample yet";
        else if (!t.endedBecause.empty())
            line << "run ended at day " << t.reachedTime / 86400.0 << " of its clock ("
                 << t.endedBecause << "), beta1 up to " << t.coveredBeta1 << " m/s scored";
        else
            line << "run at day " << t.reachedTime / 86400.0 << " of its clock, beta1 up to "
                 << t.coveredBeta1 << " m/s scored";
        if (t.alone)
            line << "; alone: "
                 << provisionalBest(*t.alone, t.aloneAtCoverageEdge, !t.endedBecause.empty());
        else if (t.coveredBeta1 > 0.0 && t.coveredBeta1 < spec.beta1Min)
            line << " (below the lower bound: nothing scored yet)";
        std::cout << line.str() << "\n";
        // Each measured point on its own: the earlier ones are covered further (and a point
        // missed by far over the whole bounds cannot be fitted by any beta1 in them).
        for (const scene::ProvisionalPoint& p : t.points) {
            std::ostringstream pl;
            pl << "    day " << p.time / 86400.0 << " (" << p.measured * 1e9 << " nm): ";
            if (p.coveredBeta1 >= spec.beta1Max)
                pl << "every beta1 scored";
            else
                pl << "beta1 up to " << p.coveredBeta1 << " m/s scored";
            if (p.closestBeta1)
                pl << "; closest at " << *p.closestBeta1 << " m/s, model - measured "
                   << p.missAtClosest * 1e9 << " nm";
            pl << readings(t, p, f, asked, "model");
            std::cout << pl.str() << "\n";
        }
        // The test's other output times (the paper's day 25): read, not scored.
        for (const scene::ProvisionalPoint& p : t.unmeasured) {
            std::ostringstream pl;
            pl << "    day " << p.time / 86400.0 << " (not measured): beta1 up to "
               << p.coveredBeta1 << " m/s covered" << readings(t, p, f, asked, "model");
            std::cout << pl.str() << "\n";
        }
    }
    // The predicted tests, read where their runs already reach.
    for (const scene::ProvisionalTarget& t : f.predictions) {
        std::ostringstream head;
        head << "  prediction of test " << t.name << ": ";
        if (t.reachedTime > 0.0 && !t.endedBecause.empty())
            head << "run ended at day " << t.reachedTime / 86400.0
                 << " of its clock, read up to there (" << t.endedBecause << ")";
        else if (t.reachedTime > 0.0)
            head << "run at day " << t.reachedTime / 86400.0 << " of its clock";
        else
            head << "no sample yet";
        std::cout << head.str() << "\n";
        if (t.reachedTime <= 0.0) continue;
        for (const scene::ProvisionalPoint& p : t.points) {
            std::ostringstream pl;
            pl << "    day " << p.time / 86400.0 << ": ";
            if (p.coveredBeta1 >= spec.beta1Max)
                pl << "every beta1 covered";
            else
                pl << "beta1 up to " << p.coveredBeta1 << " m/s covered";
            pl << readings(t, p, f, asked, "grain");
            std::cout << pl.str() << "\n";
        }
    }
    std::ostringstream line;
    line << "  " << (spec.onTests() ? "all tests" : "the fit") << ": ";
    if (!f.unavailable.empty())
        line << "nothing scored (" << f.unavailable << ")";
    else if (!f.joint)
        line << "nothing scored yet (beta1 up to " << f.coveredBeta1
             << " m/s is covered by every run)";
    else
        line << provisionalBest(*f.joint, f.jointAtCoverageEdge, f.coverageEndedByFailure)
             << " (beta1 up to " << f.coveredBeta1 << " m/s scored on every curve)";
    std::cout << line.str() << "\n";
}

}  // namespace

namespace {

/// Where each run stands and the provisional fits (the output of --status).
void printStatus(const scene::CalibrationSpec& spec, const std::filesystem::path& file,
                 std::optional<double> askedBeta1) {
    const scene::KeptRuns kept = spec.keptRuns();
    const std::vector<scene::CalibrationRunStatus> runs = scene::calibrationStatus(spec);
    const bool scoresPartWay = spec.readsRunsPartWay();
    if (askedBeta1 && !scoresPartWay)
        throw scene::ScenarioError(file.string() +
                                   ": --beta1: reads the curves of a calibration that "
                                   "fits beta1 by the time shift on planned runs (beta1 "
                                   "only, or a grid); this one uses an optimiser or does "
                                   "not fit beta1");
    // Scored before anything is printed, so that a bad --beta1 is one line.
    const std::vector<scene::ProvisionalFit> fits = scoresPartWay
                                                        ? scene::provisionalFits(spec, askedBeta1)
                                                        : std::vector<scene::ProvisionalFit>{};
    std::cout << "agedem: calibrate: " << file.string() << ": runs kept in " << kept.dir().string()
              << "\n";
    std::size_t done = 0, going = 0;
    using State = scene::KeptRunStatus::State;
    for (const scene::CalibrationRunStatus& r : runs) {
        std::ostringstream line;
        line << "  " << r.label << ": ";
        switch (r.status.state) {
            case State::Completed:
            case State::Failed: {
                ++done;
                const scene::KeptRun& k = *r.status.kept;
                line << (r.status.state == State::Completed ? "completed" : "did not complete");
                if (!k.samples.empty())
                    line << ", day " << k.samples.back().time / 86400.0 << ", convergence "
                         << k.samples.back().convergence * 1e9 << " nm";
                line << ", " << k.wallSeconds << " s";
                if (!k.message.empty()) line << " (" << k.message << ")";
                break;
            }
            case State::InProgress: {
                ++going;
                const scene::CheckpointStatus& c = *r.status.checkpoint;
                line << "in progress at its last checkpoint: day " << c.time / 86400.0 << " of "
                     << c.endTime / 86400.0 << ", " << c.failures << " failures, convergence "
                     << c.convergence * 1e9 << " nm";
                if (r.stopConvergence > 0.0) line << " (stop " << r.stopConvergence * 1e9 << " nm)";
                line << ", " << c.wallSeconds << " s";
                break;
            }
            case State::NotStarted:
                line << "not started";
                if (!r.status.note.empty()) line << " (" << r.status.note << ")";
                break;
        }
        std::cout << line.str() << "\n";
    }
    std::cout << "agedem: calibrate: " << done << " of " << runs.size() << " runs kept, " << going
              << " in progress";
    if (scene::plannedRuns(spec).empty())
        std::cout << " (an optimiser plans its trials as it goes: "
                  << (spec.onTests() ? "only the fixed components are listed)" : "none is listed)");
    std::cout << "\n";
    for (const scene::ProvisionalFit& f : fits) printProvisionalFit(f, spec, askedBeta1);
    // A grid: each seed's best point so far, among the points scored.
    if (!spec.parameters.empty())
        for (std::uint64_t seed : spec.seeds) {
            const scene::ProvisionalFit* best = nullptr;
            std::size_t scored = 0, points = 0;
            for (const scene::ProvisionalFit& f : fits) {
                if (f.seed != seed) continue;
                ++points;
                if (!f.joint) continue;
                ++scored;
                if (!best || f.joint->objective < best->joint->objective) best = &f;
            }
            std::cout << "agedem: calibrate: seed " << seed << ": ";
            if (best)
                std::cout << "best of the " << scored << " of " << points
                          << " grid points scored so far: "
                          << scene::gridPointLabel(spec, best->values) << ", beta1 "
                          << best->joint->beta1 << " m/s, objective " << best->joint->objective
                          << "\n";
            else
                std::cout << "none of the " << points << " grid points scored yet\n";
        }
}

}  // namespace

int calibrationStatusCommand(const std::filesystem::path& file, const std::string& outOverride,
                             std::optional<double> askedBeta1) {
    return exitCodeOf(file.string(), [&] {
        scene::CalibrationSpec spec = scene::parseCalibrationFile(file);
        if (!outOverride.empty()) spec.outDir = outOverride;
        const scene::KeptRuns kept = spec.keptRuns();
        if (!kept.enabled())
            throw scene::ScenarioError(file.string() +
                                       ": keep_runs: is false, so no run is kept to report on");
        printStatus(spec, file, askedBeta1);
        return 0;
    });
}

}  // namespace agedem::app
