#include <agedem/scene/Compare.hpp>
#include <agedem/scene/Output.hpp>

#include "Log.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <sstream>

namespace agedem::scene {

namespace fs = std::filesystem;
using namespace agedem::engine;

namespace {

std::string fmt(double v) {
    return formatNumber(v);
}

double maxConvergenceError(const RunResult& run, const RunResult& ref) {
    const auto& a = run.clock.samples;
    const auto& b = ref.clock.samples;
    const double scale = std::abs(b.back().convergence);
    double worst = 0.0;
    const std::size_t n = std::min(a.size(), b.size());
    for (std::size_t k = 0; k < n; ++k)
        worst = std::max(worst, std::abs(a[k].convergence - b[k].convergence));
    if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
    return scale > 0.0 ? worst / scale : worst;
}

double failureTimeError(const RunResult& run, const RunResult& ref) {
    std::map<BondId, double> tref;
    for (const auto& f : ref.failures)
        if (f.time > 0.0) tref[f.bond] = f.time;
    std::vector<double> rel;
    for (const auto& f : run.failures) {
        auto it = tref.find(f.bond);
        if (it != tref.end()) rel.push_back(std::abs(f.time - it->second) / it->second);
    }
    if (rel.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(rel.begin(), rel.end());
    const std::size_t n = rel.size();
    return n % 2 ? rel[n / 2] : 0.5 * (rel[n / 2 - 1] + rel[n / 2]);
}

std::string curveCsv(const RunResult& r) {
    std::ostringstream os;
    os << "time_s,convergence_m,failures\n";
    for (const auto& s : r.clock.samples)
        os << fmt(s.time) << "," << fmt(s.convergence) << "," << s.failures << "\n";
    return os.str();
}

std::string comparisonCsv(const std::vector<LadderRun>& ladder) {
    std::ostringstream csv;
    csv << "clock,setting,wall_s,relaxations,failures,max_convergence_error,failure_time_error,"
           "relax_cycles,relax_wall_s,corrosion_wall_s,cvode_steps,cvode_rhs_evals,"
           "cvode_root_evals,relax_error,clock_error,relax_kind,relax_ratio,servo_tolerance\n";
    for (const auto& r : ladder) {
        const auto& c = r.result.clock;
        csv << r.clock << ",\"" << r.setting << "\"," << fmt(r.clockSeconds()) << ","
            << c.relaxations << "," << r.result.failures.size() << "," << fmt(r.maxConvergenceError)
            << "," << fmt(r.failureTimeError) << "," << c.relaxCycles << "," << fmt(c.relaxSeconds)
            << "," << fmt(c.corrosionSeconds) << "," << c.integrator.steps << ","
            << c.integrator.rhsEvals << "," << c.integrator.rootEvals << "," << fmt(r.relaxError)
            << "," << fmt(r.clockError) << ","
            << (r.tolerance.relax.kind == RatioKind::Max ? "max" : "mean") << ","
            << fmt(r.tolerance.relax.ratio) << "," << fmt(r.tolerance.servoTolerance) << "\n";
    }
    return csv.str();
}

/// Equal-accuracy ratios: the cheapest event run within the target against (a) the cheapest
/// automatic stepped run with agedem's relaxation within it and (b) PSC as psc.fis runs it
/// (500-cycle blocks), if within it.
std::vector<EqualAccuracy> equalAccuracyRatios(const std::vector<LadderRun>& ladder,
                                               double target) {
    std::optional<std::size_t> bestEvent, bestStepped, psc;
    const auto cheaper = [&](std::size_t k, const std::optional<std::size_t>& than) {
        return !than || ladder[k].clockSeconds() < ladder[*than].clockSeconds();
    };
    for (std::size_t k = 0; k < ladder.size(); ++k) {
        const LadderRun& r = ladder[k];
        if (r.clockError > target) continue;
        if (r.clock == "event" && cheaper(k, bestEvent)) bestEvent = k;
        if (r.clock != "stepped" || !r.settings.stepped.automatic) continue;
        if (r.settings.stepped.relaxBlock > 0)
            psc = k;
        else if (cheaper(k, bestStepped))
            bestStepped = k;
    }
    std::vector<EqualAccuracy> out;
    const auto ratio = [&](const std::optional<std::size_t>& stepped, const std::string& key) {
        EqualAccuracy e;
        e.key = key;
        if (bestEvent && stepped) {
            e.event = bestEvent;
            e.stepped = stepped;
            const LadderRun& ev = ladder[*bestEvent];
            const LadderRun& st = ladder[*stepped];
            e.relaxationRatio =
                static_cast<double>(st.result.clock.relaxations) /
                static_cast<double>(std::max<std::size_t>(1, ev.result.clock.relaxations));
            e.wallRatio = st.clockSeconds() / ev.clockSeconds();
        }
        out.push_back(std::move(e));
    };
    ratio(bestStepped, "against_stepped_with_agedem_relaxation");
    ratio(psc, "against_psc");
    return out;
}

std::string summaryJson(const Comparison& c) {
    nlohmann::json summary;
    summary["reference"] = c.ladder.front().setting;
    summary["reference_tolerance"] = c.ladder.front().tolerance.label();
    summary["accuracy_target"] = c.accuracyTarget;
    summary["accuracy_measure"] = "clock_error (both clocks at the scene's equilibrium tolerance)";
    for (const LadderRun& r : c.ladder)
        if (r.clock == "relax" || r.clock == "reference")
            summary["relaxation_ladder"].push_back(
                {{"tolerance", r.tolerance.label()},
                 {"max_convergence_error", r.maxConvergenceError},
                 {"relaxations", r.result.clock.relaxations},
                 {"relax_cycles", r.result.clock.relaxCycles},
                 {"wall_s", r.clockSeconds()}});
    for (const EqualAccuracy& e : c.ratios) {
        if (!e.found()) {
            summary[e.key] = "no run of one clock reached 1 % of the reference";
            continue;
        }
        summary[e.key] = {{"event_setting", c.ladder[*e.event].setting},
                          {"stepped_setting", c.ladder[*e.stepped].setting},
                          {"relaxation_ratio_stepped_over_event", e.relaxationRatio},
                          {"wall_ratio_stepped_over_event", e.wallRatio}};
    }
    return summary.dump(2) + "\n";
}

}  // namespace

double LadderRun::clockSeconds() const {
    return result.clock.wallSeconds - result.clock.loadApplicationSeconds;
}

std::string EquilibriumTolerance::label() const {
    return std::string(relax.kind == RatioKind::Max ? "max " : "mean ") + fmt(relax.ratio) +
           ", servo " + fmt(servoTolerance);
}

std::vector<LadderRun> compareLadder(const corrosion::ClockSettings& base, double servoTolerance,
                                     bool quick) {
    std::vector<LadderRun> ladder;
    const EquilibriumTolerance sceneTolerance{base.relax, servoTolerance};
    auto add = [&](std::string clock, std::string setting, corrosion::ClockSettings cs,
                   const EquilibriumTolerance& tol) {
        LadderRun r;
        r.clock = std::move(clock);
        r.setting = std::move(setting);
        r.tolerance = tol;
        r.settings = std::move(cs);
        r.settings.relax = r.tolerance.relax;
        ladder.push_back(std::move(r));
    };
    // Reference: the event clock with the model-free limit (frozen deformation at a tight
    // re-equilibration trigger, relaxed at every output time) and a tight CVODE tolerance,
    // relaxed to the size-independent criterion at 1/100 of the scene's ratio and servo
    // tolerance: converged in the clock knob and in the equilibrium knob (the relaxation ladder
    // below shows the second).
    auto referenceClock = base;
    referenceClock.kind = corrosion::ClockKind::Event;
    referenceClock.event.loadModel = corrosion::LoadModelKind::FrozenDeformation;
    referenceClock.event.integrator.reequilibrationFraction = quick ? 0.01 : 0.005;
    referenceClock.event.integrator.relTol = 1e-10;
    referenceClock.event.failureWindow = 0.0;  // relaxed at every failure
    const std::string referenceLabel =
        "frozen-deformation eps=" + fmt(referenceClock.event.integrator.reequilibrationFraction) +
        " rtol=1e-10";
    auto scaled = [&](double f, RatioKind kind) {
        EquilibriumTolerance t = sceneTolerance;
        t.relax.kind = kind;
        t.relax.ratio = f * base.relax.ratio;
        t.servoTolerance = f * servoTolerance;
        return t;
    };
    const EquilibriumTolerance tight = scaled(0.01, RatioKind::Max);
    add("reference", referenceLabel + ", " + tight.label(), referenceClock, tight);
    // The relaxation ladder: the reference clock at looser tolerances, the scene's own among
    // them (its error is the relaxation part of every clock-ladder run's error).
    std::vector<EquilibriumTolerance> tolerances =
        quick ? std::vector<EquilibriumTolerance>{scaled(10.0, RatioKind::Max), sceneTolerance}
              : std::vector<EquilibriumTolerance>{
                    scaled(10.0, RatioKind::Max), scaled(1.0, RatioKind::Max),
                    scaled(0.1, RatioKind::Max), scaled(1.0, RatioKind::Mean), sceneTolerance};
    for (const EquilibriumTolerance& t : tolerances) {
        const bool onTheLadder = std::any_of(ladder.begin(), ladder.end(),
                                             [&](const LadderRun& r) { return r.tolerance == t; });
        if (!onTheLadder) add("relax", referenceLabel + ", " + t.label(), referenceClock, t);
    }
    const auto eventLadder = [&](corrosion::LoadModelKind model, const std::string& name,
                                 const std::vector<double>& epsLadder) {
        for (double eps : epsLadder) {
            auto cs = base;
            cs.kind = corrosion::ClockKind::Event;
            cs.event.loadModel = model;
            cs.event.integrator.reequilibrationFraction = eps;
            add("event", name + " eps=" + fmt(eps), cs, sceneTolerance);
        }
    };
    eventLadder(corrosion::LoadModelKind::LearnedRedistribution, "redistribution",
                quick ? std::vector<double>{0.3, 0.25}
                      : std::vector<double>{0.4, 0.3, 0.25, 0.2, 0.1, 0.05});
    eventLadder(corrosion::LoadModelKind::FrozenDeformation, "frozen-deformation",
                quick ? std::vector<double>{0.05} : std::vector<double>{0.1, 0.05, 0.02});
    // Failure windows (docs/physics.md, "Failure windows"): the scene's event settings, with
    // several failures removed by one relaxation.
    if (!quick)
        for (double w : {0.01, 0.03}) {
            auto cs = base;
            cs.kind = corrosion::ClockKind::Event;
            cs.event.failureWindow = w;
            add("event", "scene event settings, failure_window=" + fmt(w), cs, sceneTolerance);
        }
    // The other choice for the learned response across a mechanical break (docs/physics.md,
    // "Learned redistribution"), at the scene's eps.
    {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Event;
        cs.event.loadModel = corrosion::LoadModelKind::LearnedRedistribution;
        cs.event.keepLearnedAfterBreak = !base.event.keepLearnedAfterBreak;
        add("event",
            "redistribution eps=" + fmt(cs.event.integrator.reequilibrationFraction) +
                (cs.event.keepLearnedAfterBreak ? " keep_learned_after_break"
                                                : " keep_learned_after_break=false"),
            cs, sceneTolerance);
    }
    const std::vector<double> fractions =
        quick ? std::vector<double>{0.25, 0.05} : std::vector<double>{0.25, 0.1, 0.05, 0.02};
    for (double f : fractions) {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Stepped;
        cs.stepped.automatic = true;
        cs.stepped.autoFraction = f;
        // A smaller fraction alone does not tighten PSC: its error floor is set by the step
        // doubling every 4 substeps, so the ladder stretches the doubling interval to 1/f.
        cs.stepped.doublingInterval = std::max(4, static_cast<int>(std::lround(1.0 / f)));
        cs.stepped.relaxBlock = 0;
        add("stepped", "auto fraction=" + fmt(f) + " agedem-relax", cs, sceneTolerance);
    }
    // PSC as psc.fis runs it (docs/physics.md, "PSC step control"; the stepped clock's defaults):
    // the automatic step, relaxed in blocks of 500 cycles. The ladder above gives the same step
    // control agedem's relaxation (the ratio tested every relax.checkInterval cycles), the stronger
    // baseline.
    {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Stepped;
        cs.stepped = corrosion::SteppedClockSettings{};
        add("stepped", "PSC auto fraction=0.25 (psc.fis)", cs, sceneTolerance);
    }
    const std::vector<int> divisions = quick ? std::vector<int>{30} : std::vector<int>{30, 100};
    for (int n : divisions) {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Stepped;
        cs.stepped.automatic = false;
        cs.stepped.fixedStep = base.endTime / n;
        cs.stepped.relaxBlock = corrosion::kPscRelaxBlock;
        add("stepped", "PSC fixed dt=end/" + std::to_string(n) + " (psc.fis)", cs, sceneTolerance);
    }
    return ladder;
}

Comparison runComparison(const ScenarioSpec& spec, bool quick, const fs::path& outDir) {
    if (!spec.corrosion)
        throw ScenarioError(spec.file.string() + ": corrosion: compare needs a [corrosion] table");
    Comparison out;
    out.ladder = compareLadder(spec.clock, spec.platen.tolerance, quick);
    fs::create_directories(outDir);
    // One build and one load application per equilibrium tolerance: every run of a tolerance
    // starts from a copy of the same t = 0 equilibrium (bit for bit what a separate run of
    // the scene at that tolerance would do).
    std::deque<std::pair<EquilibriumTolerance, LoadedScene>> loads;  // stable references
    auto loadedFor = [&](const EquilibriumTolerance& tol) -> const LoadedScene& {
        for (const auto& [t, l] : loads)
            if (t == tol) return l;
        ScenarioSpec s = spec;
        s.clock.relax = tol.relax;
        s.platen.tolerance = tol.servoTolerance;
        LoadedScene l = applyLoad(s);
        if (!l.converged) throw RunFailed("load application at " + tol.label() + ": " + l.message);
        logger()->info("compare: load application at {}: {:.1f} s, {} failures", tol.label(),
                       l.seconds, l.failures);
        loads.emplace_back(tol, std::move(l));
        return loads.back().second;
    };
    out.sceneTolerance = {spec.clock.relax, spec.platen.tolerance};
    const LoadedScene& sceneLoad = loadedFor(out.sceneTolerance);
    out.loadSeconds = sceneLoad.seconds;
    out.loadFailures = sceneLoad.failures;
    for (auto& r : out.ladder) {
        logger()->info("compare: {} {}", r.clock, r.setting);
        r.result = runFromLoaded(loadedFor(r.tolerance), *spec.corrosion, r.settings);
        std::string tag = r.clock + "_" + r.setting;
        for (char& ch : tag)
            if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.') ch = '_';
        writeAtomically(outDir / ("curve_" + tag + ".csv"), curveCsv(r.result));
    }
    const RunResult& ref = out.ladder.front().result;
    // The reference clock at each tolerance: the row whose error is that tolerance's part.
    auto referenceClockAt = [&](const EquilibriumTolerance& tol) -> const LadderRun* {
        for (const LadderRun& r : out.ladder)
            if ((r.clock == "reference" || r.clock == "relax") && r.tolerance == tol) return &r;
        return nullptr;
    };
    for (auto& r : out.ladder) {
        r.maxConvergenceError = maxConvergenceError(r.result, ref);
        r.failureTimeError = failureTimeError(r.result, ref);
        const LadderRun* atTolerance = referenceClockAt(r.tolerance);
        r.relaxError = atTolerance ? maxConvergenceError(atTolerance->result, ref)
                                   : std::numeric_limits<double>::quiet_NaN();
        r.clockError = atTolerance ? maxConvergenceError(r.result, atTolerance->result)
                                   : std::numeric_limits<double>::quiet_NaN();
    }
    writeAtomically(outDir / "comparison.csv", comparisonCsv(out.ladder));
    out.ratios = equalAccuracyRatios(out.ladder, out.accuracyTarget);
    writeAtomically(outDir / "comparison_summary.json", summaryJson(out));
    return out;
}

}  // namespace agedem::scene
