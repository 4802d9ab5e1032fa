#include <agedem/scene/Compare.hpp>
#include <agedem/scene/Output.hpp>

#include "Log.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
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
           "cvode_root_evals\n";
    for (const auto& r : ladder) {
        const auto& c = r.result.clock;
        csv << r.clock << ",\"" << r.setting << "\"," << fmt(r.clockSeconds()) << ","
            << c.relaxations << "," << r.result.failures.size() << "," << fmt(r.maxConvergenceError)
            << "," << fmt(r.failureTimeError) << "," << c.relaxCycles << "," << fmt(c.relaxSeconds)
            << "," << fmt(c.corrosionSeconds) << "," << c.integrator.steps << ","
            << c.integrator.rhsEvals << "," << c.integrator.rootEvals << "\n";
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
        if (r.maxConvergenceError > target) continue;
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
    summary["accuracy_target"] = c.accuracyTarget;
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

std::vector<LadderRun> compareLadder(const corrosion::ClockSettings& base, bool quick) {
    std::vector<LadderRun> ladder;
    auto add = [&](std::string clock, std::string setting, corrosion::ClockSettings cs) {
        LadderRun r;
        r.clock = std::move(clock);
        r.setting = std::move(setting);
        r.settings = std::move(cs);
        ladder.push_back(std::move(r));
    };
    // Reference: the event clock with the model-free limit (frozen deformation at a tight
    // re-equilibration trigger, relaxed at every output time) and a tight CVODE tolerance.
    {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Event;
        cs.event.loadModel = corrosion::LoadModelKind::FrozenDeformation;
        cs.event.integrator.reequilibrationFraction = quick ? 0.01 : 0.005;
        cs.event.integrator.relTol = 1e-10;
        add("reference",
            "frozen-deformation eps=" + fmt(cs.event.integrator.reequilibrationFraction) +
                " rtol=1e-10",
            cs);
    }
    const auto eventLadder = [&](corrosion::LoadModelKind model, const std::string& name,
                                 const std::vector<double>& epsLadder) {
        for (double eps : epsLadder) {
            auto cs = base;
            cs.kind = corrosion::ClockKind::Event;
            cs.event.loadModel = model;
            cs.event.integrator.reequilibrationFraction = eps;
            add("event", name + " eps=" + fmt(eps), cs);
        }
    };
    eventLadder(corrosion::LoadModelKind::LearnedRedistribution, "redistribution",
                quick ? std::vector<double>{0.3, 0.25}
                      : std::vector<double>{0.4, 0.3, 0.25, 0.2, 0.1, 0.05});
    eventLadder(corrosion::LoadModelKind::FrozenDeformation, "frozen-deformation",
                quick ? std::vector<double>{0.05} : std::vector<double>{0.1, 0.05, 0.02});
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
        add("stepped", "auto fraction=" + fmt(f) + " agedem-relax", cs);
    }
    // PSC as psc.fis runs it (docs/physics.md, "PSC step control"; the stepped clock's defaults):
    // the automatic step, relaxed in blocks of 500 cycles. The ladder above gives the same step
    // control agedem's relaxation (the ratio tested every relax.checkInterval cycles), the stronger
    // baseline.
    {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Stepped;
        cs.stepped = corrosion::SteppedClockSettings{};
        add("stepped", "PSC auto fraction=0.25 (psc.fis)", cs);
    }
    const std::vector<int> divisions = quick ? std::vector<int>{30} : std::vector<int>{30, 100};
    for (int n : divisions) {
        auto cs = base;
        cs.kind = corrosion::ClockKind::Stepped;
        cs.stepped.automatic = false;
        cs.stepped.fixedStep = base.endTime / n;
        cs.stepped.relaxBlock = corrosion::kPscRelaxBlock;
        add("stepped", "PSC fixed dt=end/" + std::to_string(n) + " (psc.fis)", cs);
    }
    return ladder;
}

Comparison runComparison(const ScenarioSpec& spec, bool quick, const fs::path& outDir) {
    if (!spec.corrosion)
        throw ScenarioError(spec.file.string() + ": corrosion: compare needs a [corrosion] table");
    Comparison out;
    out.ladder = compareLadder(spec.clock, quick);
    fs::create_directories(outDir);
    // One build and one load application for the whole ladder: every run starts from a copy
    // of the same t = 0 equilibrium (bit for bit what a separate run would do).
    const LoadedScene loaded = applyLoad(spec);
    if (!loaded.converged) throw RunFailed("load application: " + loaded.message);
    out.loadSeconds = loaded.seconds;
    out.loadFailures = loaded.failures;
    logger()->info("compare: load application shared by all runs: {:.1f} s, {} failures",
                   loaded.seconds, loaded.failures);
    for (auto& r : out.ladder) {
        logger()->info("compare: {} {}", r.clock, r.setting);
        r.result = runFromLoaded(loaded, *spec.corrosion, r.settings);
        std::string tag = r.clock + "_" + r.setting;
        for (char& ch : tag)
            if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.') ch = '_';
        writeAtomically(outDir / ("curve_" + tag + ".csv"), curveCsv(r.result));
    }
    const RunResult& ref = out.ladder.front().result;
    for (auto& r : out.ladder) {
        r.maxConvergenceError = maxConvergenceError(r.result, ref);
        r.failureTimeError = failureTimeError(r.result, ref);
    }
    writeAtomically(outDir / "comparison.csv", comparisonCsv(out.ladder));
    out.ratios = equalAccuracyRatios(out.ladder, out.accuracyTarget);
    writeAtomically(outDir / "comparison_summary.json", summaryJson(out));
    return out;
}

}  // namespace agedem::scene
