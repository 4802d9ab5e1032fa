#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

namespace agedem::scene {

namespace fs = std::filesystem;
using namespace agedem::engine;

namespace {

/// Writes `text` to path atomically: a temporary sibling, then rename (POSIX rename replaces).
void writeAtomically(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
        f << text;
        if (!f) throw std::runtime_error(tmp.string() + ": write failed");
    }
    fs::rename(tmp, path);
}

std::string fmt(double v) {
    std::ostringstream os;
    os << std::setprecision(10) << v;
    return os.str();
}

}  // namespace

RunResult runScene(const ScenarioSpec& spec) {
    BuiltScene scene = buildScene(spec);
    RunResult out;
    out.build = scene.report;
    Simulation& sim = scene.sim;
    if (spec.corrosion) {
        out.clock = corrosion::runClock(sim, *spec.corrosion, spec.clock);
    } else {
        // No corrosion: the scene is load application only; nothing allocates an ODE solver.
        const auto t0 = std::chrono::steady_clock::now();
        const RelaxResult r = sim.relax(spec.relax);
        corrosion::ConvergenceSample s;
        s.platenForce = sim.wallForce(sim.servo().wall);
        s.activeBonds = sim.bonds()->activeCount();
        out.clock.samples.push_back(s);
        out.clock.loadApplicationFailures = sim.failures().size();
        out.clock.failures = sim.failures().size();
        out.clock.worstServoError = sim.servoError();
        out.clock.completed = r.converged;
        out.clock.message = r.message;
        out.clock.relaxCycles = r.cycles;
        out.clock.wallSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        out.clock.loadApplicationSeconds = out.clock.wallSeconds;
    }
    out.failures = sim.failures();
    out.stateHash = sim.stateHash();
    return out;
}

LoadedScene applyLoad(const ScenarioSpec& spec) {
    LoadedScene out;
    out.scene = buildScene(spec);
    out.relax = spec.clock.relax;
    const auto t0 = std::chrono::steady_clock::now();
    out.scene.sim.setTime(0.0);  // as runClock does before its load application
    const RelaxResult r = out.scene.sim.relax(out.relax);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.failures = out.scene.sim.failures().size();
    out.converged = r.converged;
    out.message = r.message;
    return out;
}

RunResult runFromLoaded(const LoadedScene& loaded, const corrosion::CorrosionLaw& law,
                        const corrosion::ClockSettings& settings) {
    if (!(settings.relax == loaded.relax))
        throw ParameterError("clock.relax: must be the criterion the shared load application used");
    RunResult out;
    out.build = loaded.scene.report;
    Simulation sim = loaded.scene.sim.clone();
    out.clock = corrosion::runClock(sim, law, settings);
    // The clock saw the load application as already done (0 cycles, no failures): add it back.
    out.clock.wallSeconds += loaded.seconds;
    out.clock.loadApplicationSeconds += loaded.seconds;
    out.clock.loadApplicationFailures += loaded.failures;
    out.clock.failures += loaded.failures;
    out.failures = sim.failures();
    out.stateHash = sim.stateHash();
    return out;
}

void writeRunOutputs(const ScenarioSpec& spec, const RunResult& run, const fs::path& dir) {
    fs::create_directories(dir);
    std::ostringstream conv;
    conv << "# agedem convergence: platen approach since the t = 0 equilibrium (one contact "
            "region, this scene only)\n";
    conv << "time_s,convergence_m,platen_force_N,failures,active_bonds\n";
    for (const auto& s : run.clock.samples)
        conv << fmt(s.time) << "," << fmt(s.convergence) << "," << fmt(s.platenForce) << ","
             << s.failures << "," << s.activeBonds << "\n";
    writeAtomically(dir / "convergence.csv", conv.str());

    std::ostringstream fail;
    fail << "bond,particle1,particle2,time_s,cause,sigma_Pa,tau_Pa,radius_m,x_m,y_m,z_m\n";
    for (const auto& f : run.failures)
        fail << f.bond << "," << f.particle1 << "," << f.particle2 << "," << fmt(f.time) << ","
             << toString(f.cause) << "," << fmt(f.sigma) << "," << fmt(f.tau) << ","
             << fmt(f.radius) << "," << fmt(f.position.x()) << "," << fmt(f.position.y()) << ","
             << fmt(f.position.z()) << "\n";
    writeAtomically(dir / "failures.csv", fail.str());

    std::map<std::string, std::size_t> causes;
    for (const auto& f : run.failures) ++causes[std::string(toString(f.cause))];
    nlohmann::json j;
    j["scene"] = spec.name;
    j["scenario_file"] = spec.file.string();
    j["seed"] = spec.seed;
    j["particles_packed"] = run.build.packedParticles;
    j["particles"] = run.build.particles;
    j["bonds"] = run.build.bonds;
    j["mean_radius_m"] = run.build.meanRadius;
    j["porosity"] = run.build.porosity;
    j["packing_s"] = run.build.packingSeconds;
    if (spec.surface) {
        j["surface_target_rms_m"] = spec.surface->rms;
        j["carved_envelope_rms_m"] = run.build.carvedRms;
        j["surface_rms_at_samples_m"] = run.build.surfaceRms;
    }
    j["clock"] = !spec.corrosion                                  ? "none"
                 : spec.clock.kind == corrosion::ClockKind::Event ? "event"
                                                                  : "stepped";
    j["end_time_s"] = spec.corrosion ? spec.clock.endTime : 0.0;
    j["completed"] = run.clock.completed;
    j["message"] = run.clock.message;
    j["failures_total"] = run.failures.size();
    j["failures_load_application"] = run.clock.loadApplicationFailures;
    j["failures_by_cause"] = causes;
    j["relaxations"] = run.clock.relaxations;
    j["relax_cycles"] = run.clock.relaxCycles;
    j["relax_wall_s"] = run.clock.relaxSeconds;
    j["corrosion_wall_s"] = run.clock.corrosionSeconds;
    j["worst_servo_error"] = run.clock.worstServoError;
    j["clock_wall_s"] = run.clock.wallSeconds;
    j["load_application_wall_s"] = run.clock.loadApplicationSeconds;
    j["cvode_steps"] = run.clock.integrator.steps;
    j["cvode_rhs_evals"] = run.clock.integrator.rhsEvals;
    j["cvode_root_evals"] = run.clock.integrator.rootEvals;
    j["final_convergence_m"] =
        run.clock.samples.empty() ? 0.0 : run.clock.samples.back().convergence;
    j["state_hash"] = fmt::format("{:016x}", run.stateHash);
    writeAtomically(dir / "summary.json", j.dump(2) + "\n");
}

int runCommand(const fs::path& scene, const std::string& outOverride) {
    ScenarioSpec spec;
    try {
        spec = parseScenarioFile(scene);
    } catch (const ScenarioError& e) {
        std::cerr << "agedem: " << e.what() << "\n";
        return 2;
    }
    if (!outOverride.empty()) spec.output.dir = outOverride;
    RunResult run;
    try {
        run = runScene(spec);
    } catch (const std::invalid_argument& e) {  // engine::ParameterError included
        std::cerr << "agedem: " << scene.string() << ": " << e.what() << "\n";
        return 2;
    }
    writeRunOutputs(spec, run, spec.output.dir);
    const auto& c = run.clock;
    std::cout << "agedem: " << spec.name << ": " << run.build.particles << " particles, "
              << run.build.bonds << " bonds; " << run.failures.size() << " failures ("
              << c.loadApplicationFailures << " at load application); final convergence "
              << (c.samples.empty() ? 0.0 : c.samples.back().convergence)
              << " m at t = " << (c.samples.empty() ? 0.0 : c.samples.back().time) << " s; "
              << c.relaxations << " relaxations, clock " << c.wallSeconds
              << " s; worst servo error " << c.worstServoError << "\n  outputs in "
              << spec.output.dir.string() << "\n";
    if (!c.completed) {
        std::cerr << "agedem: run did not complete: " << c.message << "\n";
        return 1;
    }
    return 0;
}

// ---- compare --------------------------------------------------------------------------------

namespace {

struct LadderRun {
    std::string clock, setting;
    corrosion::ClockSettings settings;
    RunResult result;
    double maxConvergenceError = 0.0, failureTimeError = 0.0;
};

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

/// Wall time of the time integration alone: the load application (identical for every run of
/// the ladder: same scene, same t = 0 relaxation) is excluded.
double clockSeconds(const LadderRun& r) {
    return r.result.clock.wallSeconds - r.result.clock.loadApplicationSeconds;
}

std::string curveCsv(const RunResult& r) {
    std::ostringstream os;
    os << "time_s,convergence_m,failures\n";
    for (const auto& s : r.clock.samples)
        os << fmt(s.time) << "," << fmt(s.convergence) << "," << s.failures << "\n";
    return os.str();
}

}  // namespace

int compareCommand(const fs::path& scene, const fs::path& outDir, bool quick) {
    ScenarioSpec spec;
    try {
        spec = parseScenarioFile(scene);
        if (!spec.corrosion)
            throw ScenarioError(scene.string() + ": corrosion: compare needs a [corrosion] table");
    } catch (const ScenarioError& e) {
        std::cerr << "agedem: " << e.what() << "\n";
        return 2;
    }
    std::vector<LadderRun> ladder;
    auto add = [&](std::string clock, std::string setting, corrosion::ClockSettings cs) {
        LadderRun r;
        r.clock = std::move(clock);
        r.setting = std::move(setting);
        r.settings = std::move(cs);
        ladder.push_back(std::move(r));
    };
    const corrosion::ClockSettings base = spec.clock;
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
    // PSC as psc.fis runs it (physics.md 5.2; the stepped clock's defaults): the automatic step,
    // relaxed in blocks of 500 cycles. The ladder above gives the same step control agedem's
    // relaxation (the ratio tested every relax.checkInterval cycles), the stronger baseline.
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
    fs::create_directories(outDir);
    // One build and one load application for the whole ladder: every run starts from a copy
    // of the same t = 0 equilibrium (bit for bit what a separate run would do).
    LoadedScene loaded;
    try {
        loaded = applyLoad(spec);
    } catch (const std::invalid_argument& e) {  // engine::ParameterError included
        std::cerr << "agedem: " << scene.string() << ": " << e.what() << "\n";
        return 2;
    }
    if (!loaded.converged) {
        std::cerr << "agedem: " << scene.string() << ": load application: " << loaded.message
                  << "\n";
        return 1;
    }
    spdlog::info("compare: load application shared by all runs: {:.1f} s, {} failures",
                 loaded.seconds, loaded.failures);
    for (auto& r : ladder) {
        spdlog::info("compare: {} {}", r.clock, r.setting);
        try {
            r.result = runFromLoaded(loaded, *spec.corrosion, r.settings);
        } catch (const std::invalid_argument& e) {  // engine::ParameterError included
            std::cerr << "agedem: " << scene.string() << ": " << e.what() << "\n";
            return 2;
        }
        std::string tag = r.clock + "_" + r.setting;
        for (char& ch : tag)
            if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.') ch = '_';
        writeAtomically(outDir / ("curve_" + tag + ".csv"), curveCsv(r.result));
    }
    const RunResult& ref = ladder.front().result;
    std::ostringstream csv;
    csv << "clock,setting,wall_s,relaxations,failures,max_convergence_error,failure_time_error,"
           "relax_cycles,relax_wall_s,corrosion_wall_s,cvode_steps,cvode_rhs_evals,"
           "cvode_root_evals\n";
    std::cout << std::left << std::setw(10) << "clock" << std::setw(42) << "setting"
              << std::setw(10) << "wall_s" << std::setw(13) << "relaxations" << std::setw(10)
              << "failures" << std::setw(14) << "max_conv_err"
              << "fail_time_err\n";
    for (auto& r : ladder) {
        r.maxConvergenceError = maxConvergenceError(r.result, ref);
        r.failureTimeError = failureTimeError(r.result, ref);
        const auto& c = r.result.clock;
        csv << r.clock << ",\"" << r.setting << "\"," << fmt(clockSeconds(r)) << ","
            << c.relaxations << "," << r.result.failures.size() << "," << fmt(r.maxConvergenceError)
            << "," << fmt(r.failureTimeError) << "," << c.relaxCycles << "," << fmt(c.relaxSeconds)
            << "," << fmt(c.corrosionSeconds) << "," << c.integrator.steps << ","
            << c.integrator.rhsEvals << "," << c.integrator.rootEvals << "\n";
        std::cout << std::left << std::setw(10) << r.clock << std::setw(42) << r.setting
                  << std::setw(10) << std::setprecision(4) << clockSeconds(r) << std::setw(13)
                  << c.relaxations << std::setw(10) << r.result.failures.size() << std::setw(14)
                  << r.maxConvergenceError << r.failureTimeError << "\n";
    }
    writeAtomically(outDir / "comparison.csv", csv.str());

    // Equal-accuracy ratios: the cheapest event run within 1 % of the reference against (a) the
    // cheapest automatic stepped run with agedem's relaxation within 1 % and (b) PSC as psc.fis
    // runs it (500-cycle blocks), if within 1 %.
    const LadderRun* bestEvent = nullptr;
    const LadderRun* bestStepped = nullptr;
    const LadderRun* psc = nullptr;
    for (const auto& r : ladder) {
        if (r.maxConvergenceError > 0.01) continue;
        if (r.clock == "event" && (!bestEvent || clockSeconds(r) < clockSeconds(*bestEvent)))
            bestEvent = &r;
        if (r.clock != "stepped" || !r.settings.stepped.automatic) continue;
        if (r.settings.stepped.relaxBlock > 0)
            psc = &r;
        else if (!bestStepped || clockSeconds(r) < clockSeconds(*bestStepped))
            bestStepped = &r;
    }
    nlohmann::json summary;
    summary["reference"] = ladder.front().setting;
    summary["accuracy_target"] = 0.01;
    const auto ratios = [&](const LadderRun* stepped, const std::string& key) {
        if (!bestEvent || !stepped) {
            summary[key] = "no run of one clock reached 1 % of the reference";
            std::cout << key << ": no run of one clock reached 1 % of the reference\n";
            return;
        }
        const double relaxRatio =
            static_cast<double>(stepped->result.clock.relaxations) /
            static_cast<double>(std::max<std::size_t>(1, bestEvent->result.clock.relaxations));
        const double wallRatio = clockSeconds(*stepped) / clockSeconds(*bestEvent);
        summary[key] = {{"event_setting", bestEvent->setting},
                        {"stepped_setting", stepped->setting},
                        {"relaxation_ratio_stepped_over_event", relaxRatio},
                        {"wall_ratio_stepped_over_event", wallRatio}};
        std::cout << "at max_convergence_error <= 1 %: event (" << bestEvent->setting << ") vs "
                  << "stepped (" << stepped->setting << "): " << relaxRatio
                  << "x fewer relaxations, " << wallRatio << "x less wall time\n";
    };
    ratios(bestStepped, "against_stepped_with_agedem_relaxation");
    ratios(psc, "against_psc");
    writeAtomically(outDir / "comparison_summary.json", summary.dump(2) + "\n");

    // Error against wall time, both clocks (gnuplot, when available).
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,600\nset output '" << (outDir / "comparison.png").string()
       << "'\nset datafile separator ','\nset logscale xy\nset xlabel 'wall time of the clock (s)'"
          "\nset ylabel 'max convergence error / final convergence'\nset key top right\n"
          "set title 'agedem: what accuracy costs in time'\n"
       << "plot '" << (outDir / "comparison.csv").string()
       << "' using ((strcol(1) eq 'event' && strstrt(strcol(2), 'redistribution') > 0) ? $3 : "
          "1/0):($6 > 0 ? $6 : 1e-6) with linespoints pt 7 title 'event clock, learned "
          "redistribution (eps ladder)', '' using ((strcol(1) eq 'event' && strstrt(strcol(2), "
          "'frozen') > 0) ? $3 : 1/0):($6 > 0 ? $6 : 1e-6) with linespoints pt 9 title 'event "
          "clock, frozen deformation (eps ladder)', '' using ((strcol(1) eq 'stepped' && "
          "strstrt(strcol(2), 'psc.fis') > 0) ? $3 : 1/0):6 with points pt 5 ps 1.5 title "
          "'stepped clock, PSC (psc.fis)', '' using ((strcol(1) eq 'stepped' && "
          "strstrt(strcol(2), 'psc.fis') == 0) ? $3 : 1/0):6 with points pt 4 ps 1.5 title "
          "'stepped clock, PSC step control + agedem relaxation'\n";
    writeAtomically(outDir / "comparison.gp", gp.str());
    if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
        const std::string cmd = "gnuplot '" + (outDir / "comparison.gp").string() + "' 2>/dev/null";
        if (std::system(cmd.c_str()) != 0)
            spdlog::warn("compare: gnuplot failed; see comparison.gp");
    } else {
        spdlog::warn("compare: gnuplot not found; comparison.gp written, no picture");
    }
    return 0;
}

}  // namespace agedem::scene
