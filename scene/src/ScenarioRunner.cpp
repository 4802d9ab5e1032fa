#include <agedem/scene/Output.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include "SummaryJson.hpp"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <chrono>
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

}  // namespace

nlohmann::json convergenceAtDays(const std::vector<corrosion::ConvergenceSample>& samples) {
    // Whole-day output times (the paper reports 1, 5, 20 and 25 days), keyed by the day.
    nlohmann::json j = nlohmann::json::object();
    for (const auto& s : samples) {
        const double days = s.time / 86400.0;
        const double whole = std::round(days);
        if (whole >= 1.0 && std::abs(days - whole) < 1e-9 * whole)
            j[std::to_string(static_cast<long>(whole))] = s.convergence * 1e9;
    }
    return j;
}

nlohmann::json settingsJson(const ScenarioSpec& spec) {
    nlohmann::json s;
    s["geometry_radius_m"] = spec.geometry.radius;
    s["platen_force_N"] = spec.platen.force;
    s["bond_tensile_strength_Pa"] = spec.bonds.tensileStrength;
    s["bond_shear_strength_Pa"] = spec.bonds.shearStrength;
    if (spec.surface) s["surface_rms_m"] = spec.surface->rms;
    if (spec.corrosion) {
        s["beta1_m_per_s"] = spec.corrosion->beta1;
        s["beta2"] = spec.corrosion->beta2;
        s["activation_stress_Pa"] = spec.corrosion->activationStress;
        s["clock"] = spec.clock.kind == corrosion::ClockKind::Event ? "event" : "stepped";
        s["end_time_s"] = spec.clock.endTime;
        s["eps"] = spec.clock.event.integrator.reequilibrationFraction;
    }
    s["relax_ratio"] = spec.relax.ratio;
    s["relax_kind"] = spec.relax.kind == engine::RatioKind::Max ? "max" : "mean";
    s["relax_method"] =
        spec.relax.method == engine::EquilibriumMethod::Implicit ? "implicit" : "damped";
    return s;
}

double loadApplicationTravel(const BuildReport& build, const corrosion::ClockReport& clock) {
    // The t = 0 sample exists only once the load application has converged (runClock).
    if (clock.samples.empty()) return std::numeric_limits<double>::quiet_NaN();
    return build.topZ - clock.platenAtLoad.z();
}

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
        s.platenContacts = sim.wallContactCount(sim.servo().wall);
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
        out.clock.platenAtLoad = sim.wall(sim.servo().wall).point;
    }
    out.loadApplicationTravel = loadApplicationTravel(out.build, out.clock);
    if (!out.clock.completed && !spec.corrosion)
        out.loadApplicationTravel = std::numeric_limits<double>::quiet_NaN();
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
    out.loadApplicationTravel = loadApplicationTravel(out.build, out.clock);
    out.failures = sim.failures();
    out.stateHash = sim.stateHash();
    return out;
}

void writeRunOutputs(const ScenarioSpec& spec, const RunResult& run, const fs::path& dir) {
    fs::create_directories(dir);
    std::ostringstream conv;
    conv << "# agedem convergence: platen approach since the t = 0 equilibrium (one contact "
            "region, this scene only)\n";
    conv << "time_s,convergence_m,platen_force_N,platen_force_error,failures,active_bonds,"
            "contact_points,failures_tension,failures_shear,failures_stress_corrosion,"
            "failures_implosion\n";
    for (const auto& s : run.clock.samples) {
        conv << fmt(s.time) << "," << fmt(s.convergence) << "," << fmt(s.platenForce) << ","
             << fmt(std::abs(s.platenForce - spec.platen.force) / spec.platen.force) << ","
             << s.failures << "," << s.activeBonds << "," << s.platenContacts;
        for (const std::size_t n : s.failuresByCause) conv << "," << n;
        conv << "\n";
    }
    writeAtomically(dir / "convergence.csv", conv.str());

    std::ostringstream fail;
    fail << "bond,particle1,particle2,time_s,cause,sigma_Pa,tau_Pa,radius_m,x_m,y_m,z_m,"
            "initial_diameter_m,final_diameter_m\n";
    for (const auto& f : run.failures)
        fail << f.bond << "," << f.particle1 << "," << f.particle2 << "," << fmt(f.time) << ","
             << toString(f.cause) << "," << fmt(f.sigma) << "," << fmt(f.tau) << ","
             << fmt(f.radius) << "," << fmt(f.position.x()) << "," << fmt(f.position.y()) << ","
             << fmt(f.position.z()) << "," << fmt(2.0 * f.initialRadius) << ","
             << fmt(2.0 * f.radius) << "\n";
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
    j["stopped_at_convergence"] = run.clock.stoppedAtConvergence;
    j["failures_total"] = run.failures.size();
    j["failures_load_application"] = run.clock.loadApplicationFailures;
    j["failures_by_cause"] = causes;
    j["relaxations"] = run.clock.relaxations;
    if (spec.corrosion && spec.clock.kind == corrosion::ClockKind::Event)
        j["relaxations_by_cause"] = {{"failure", run.clock.relaxationsAfterFailure},
                                     {"trigger", run.clock.relaxationsAtTrigger},
                                     {"output", run.clock.relaxationsAtOutput}};
    j["relax_cycles"] = run.clock.relaxCycles;
    j["relax_wall_s"] = run.clock.relaxSeconds;
    j["corrosion_wall_s"] = run.clock.corrosionSeconds;
    j["worst_servo_error"] = run.clock.worstServoError;
    j["clock_wall_s"] = run.clock.wallSeconds;
    j["load_application_wall_s"] = run.clock.loadApplicationSeconds;
    if (std::isfinite(run.loadApplicationTravel))
        j["load_application_travel_m"] = run.loadApplicationTravel;
    else
        j["load_application_travel_m"] = nullptr;
    j["cvode_steps"] = run.clock.integrator.steps;
    j["cvode_rhs_evals"] = run.clock.integrator.rhsEvals;
    j["cvode_root_evals"] = run.clock.integrator.rootEvals;
    // CVODE restarts (re-initialisations and rebuilds of a resized session): one per
    // equilibrium; a (de)activation between equilibria restarts nothing (docs/physics.md,
    // "Event clock").
    j["cvode_reinits"] = run.clock.integrator.reinits;
    j["cvode_sessions"] = run.clock.integrator.sessions;
    j["redistribution_windows"] = {{"learned", run.clock.windowsLearned},
                                   {"discarded", run.clock.windowsDiscarded}};
    j["final_convergence_m"] =
        run.clock.samples.empty() ? 0.0 : run.clock.samples.back().convergence;
    j["state_hash"] = fmt::format("{:016x}", run.stateHash);
    j["version"] = kVersion;
    j["settings"] = settingsJson(spec);
    if (!run.clock.samples.empty())
        j["contact_points"] = {{"start", run.clock.samples.front().platenContacts},
                               {"end", run.clock.samples.back().platenContacts}};
    j["convergence_nm_at_days"] = convergenceAtDays(run.clock.samples);
    if (spec.geometry.hertz) j["hertz_contact_radius_m"] = spec.geometry.radius;
    if (spec.lateral) {
        j["lateral_stress_Pa"] = spec.lateral->stress;
        j["lateral_area_m2"] = run.build.lateralArea;
    }
    writeAtomically(dir / "summary.json", j.dump(2) + "\n");
}

}  // namespace agedem::scene
