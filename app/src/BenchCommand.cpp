#include "ExitCodes.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/scene/Bench.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <iostream>

namespace agedem::app {

namespace {

// The LAMMPS bpm/rotational anchor (peers.md section 9), per core.
constexpr double kLammpsBondEvalsPerSecond = 4.4e6;
constexpr double kLammpsParticleStepsPerSecond = 0.75e6;

std::string outcome(const engine::RelaxResult& r) {
    return r.converged ? "converged" : r.message;
}

void print(const BenchOptions& o, const scene::BenchReport& b) {
    std::cout << "agedem bench: bonded disk of ~" << o.particles << " particles\n";
    for (const scene::BenchThroughput& t : b.throughput) {
        if (t.threads == 1)
            std::cout << "  " << b.particles << " particles, " << b.bonds << " bonds, packing "
                      << b.packingSeconds << " s" << std::endl;
        std::cout << "  threads " << t.threads << ": force evaluation " << t.forceSeconds * 1e3
                  << " ms (" << t.bondEvalsPerSecond / 1e6
                  << " M bond evals/s incl. contacts and gather), "
                  << "cycle " << t.cycleSeconds * 1e3 << " ms (" << t.particleStepsPerSecond / 1e6
                  << " M particle-steps/s)" << std::endl;
        if (t.threads == 1) {
            std::cout << "  load application: " << b.loadApplication.cycles << " cycles, "
                      << b.loadApplicationSeconds * 1e3 << " ms, " << outcome(b.loadApplication)
                      << std::endl;
            std::cout << "  re-equilibration after one bond failure: " << b.afterFailure.cycles
                      << " cycles, " << b.afterFailureSeconds * 1e3 << " ms ("
                      << outcome(b.afterFailure) << ")" << std::endl;
            std::cout << "  to max ratio " << b.equilibriumRatio
                      << ": implicit set-up (factorization) " << b.implicitSetupSeconds * 1e3
                      << " ms; after one failure implicit " << b.afterFailureImplicitSeconds * 1e3
                      << " ms (" << b.afterFailureImplicit.iterations << " iterations, "
                      << outcome(b.afterFailureImplicit) << "), damped global "
                      << b.afterFailureGlobalSeconds * 1e3 << " ms (" << b.afterFailureGlobal.cycles
                      << " cycles, " << outcome(b.afterFailureGlobal) << "): ratio "
                      << b.afterFailureGlobalSeconds / b.afterFailureImplicitSeconds
                      << "x; platen position difference " << b.equilibriumErrorOfMove
                      << " of the failure's platen move, " << b.equilibriumErrorOfPosition
                      << " of the position" << std::endl;
            std::cout << "  to max ratio " << b.equilibriumRatio
                      << ": after one failure adaptive viscous damping "
                      << b.afterFailureViscousSeconds * 1e3 << " ms ("
                      << b.afterFailureViscous.cycles << " cycles, "
                      << outcome(b.afterFailureViscous) << "): ratio "
                      << b.afterFailureGlobalSeconds / b.afterFailureViscousSeconds
                      << "x against local damping; platen position difference "
                      << b.viscousEquilibriumErrorOfMove << " of the failure's platen move"
                      << std::endl;
            if (const auto& f = b.frictionless)
                std::cout << "  frictionless copy (unique equilibrium): set-up "
                          << f->implicitSetupSeconds * 1e3 << " ms; after one failure implicit "
                          << f->implicitSeconds * 1e3 << " ms (" << f->implicit.iterations
                          << " iterations, " << outcome(f->implicit) << "), damped global "
                          << f->globalSeconds * 1e3 << " ms (" << f->global.cycles << " cycles, "
                          << outcome(f->global) << "): ratio "
                          << f->globalSeconds / f->implicitSeconds
                          << "x; platen position difference " << f->errorOfMove
                          << " of the failure's platen move; against a tight reference: implicit "
                          << f->implicitErrorOfMove << ", damped global " << f->globalErrorOfMove
                          << ", adaptive viscous " << f->viscousErrorOfMove << " ("
                          << f->viscous.cycles << " cycles against " << f->global.cycles << ")"
                          << std::endl;
            if (const auto& d = b.disturbance) {
                std::cout << "  reach of that failure at max ratio " << d->tolerance << ": "
                          << d->extent << " of " << d->particles
                          << " particles move by more than the tolerance (" << d->extentLocal
                          << " without the platen mode), out to " << d->extentRadius
                          << " mean diameters (disk radius " << d->diskRadius << ")\n";
                for (const scene::BenchLocalRegion& r : d->ladder)
                    std::cout << "    local relaxation of a ball of " << r.radius << " diameters ("
                              << r.active << " particles, " << r.cycles
                              << " cycles): whole-disk max ratio " << r.wholeRatio << ", " << r.over
                              << " particles over the tolerance\n";
            }
        }
    }
}

}  // namespace

int runBench(const BenchOptions& o) {
    if (o.particles < 1000 || o.repeats < 1) {
        std::cerr << "agedem bench: --particles must be >= 1000 and --repeats >= 1\n";
        return 2;
    }
    return exitCodeOf("bench", [&] {
        scene::BenchSettings s;
        s.particles = o.particles;
        s.repeats = o.repeats;
        s.seed = o.seed;
        const scene::BenchReport b = scene::runBench(s);
        print(o, b);
        const double evals1 = b.throughput.at(0).bondEvalsPerSecond;
        const double evals2 = b.throughput.at(1).bondEvalsPerSecond;
        const double steps1 = b.throughput.at(0).particleStepsPerSecond;
        nlohmann::json out;
        out["particles"] = b.particles;
        out["bonds"] = b.bonds;
        out["packing_s"] = b.packingSeconds;
        out["relax_load_cycles"] = b.loadApplication.cycles;
        out["relax_load_ms"] = b.loadApplicationSeconds * 1e3;
        out["relax_after_failure_cycles"] = b.afterFailure.cycles;
        out["relax_after_failure_ms"] = b.afterFailureSeconds * 1e3;
        out["relax_equilibrium_max_ratio"] = b.equilibriumRatio;
        out["relax_implicit_setup_ms"] = b.implicitSetupSeconds * 1e3;
        out["relax_after_failure_implicit_ms"] = b.afterFailureImplicitSeconds * 1e3;
        out["relax_after_failure_implicit_iterations"] = b.afterFailureImplicit.iterations;
        out["relax_after_failure_global_ms"] = b.afterFailureGlobalSeconds * 1e3;
        out["relax_after_failure_global_cycles"] = b.afterFailureGlobal.cycles;
        out["relax_after_failure_implicit_speedup"] =
            b.afterFailureGlobalSeconds / b.afterFailureImplicitSeconds;
        out["relax_after_failure_adaptive_viscous_ms"] = b.afterFailureViscousSeconds * 1e3;
        out["relax_after_failure_adaptive_viscous_cycles"] = b.afterFailureViscous.cycles;
        out["relax_after_failure_adaptive_viscous_speedup"] =
            b.afterFailureGlobalSeconds / b.afterFailureViscousSeconds;
        out["relax_after_failure_adaptive_viscous_equilibrium_error"] =
            b.viscousEquilibriumErrorOfMove;
        out["relax_after_failure_equilibrium_error"] = b.equilibriumErrorOfMove;
        out["relax_after_failure_equilibrium_error_of_position"] = b.equilibriumErrorOfPosition;
        out["relax_after_failure_implicit_factorizations"] = b.afterFailureImplicit.factorizations;
        if (const auto& f = b.frictionless) {
            out["frictionless_relax_implicit_setup_ms"] = f->implicitSetupSeconds * 1e3;
            out["frictionless_relax_after_failure_implicit_ms"] = f->implicitSeconds * 1e3;
            out["frictionless_relax_after_failure_implicit_iterations"] = f->implicit.iterations;
            out["frictionless_relax_after_failure_global_ms"] = f->globalSeconds * 1e3;
            out["frictionless_relax_after_failure_implicit_speedup"] =
                f->globalSeconds / f->implicitSeconds;
            out["frictionless_relax_after_failure_equilibrium_error"] = f->errorOfMove;
            out["frictionless_relax_after_failure_implicit_error_vs_tight"] =
                f->implicitErrorOfMove;
            out["frictionless_relax_after_failure_global_error_vs_tight"] = f->globalErrorOfMove;
            out["frictionless_relax_after_failure_global_cycles"] = f->global.cycles;
            out["frictionless_relax_after_failure_adaptive_viscous_cycles"] = f->viscous.cycles;
            out["frictionless_relax_after_failure_adaptive_viscous_error_vs_tight"] =
                f->viscousErrorOfMove;
        }
        if (const auto& d = b.disturbance) {
            out["disturbance_extent_particles"] = d->extent;
            out["disturbance_extent_without_platen_mode_particles"] = d->extentLocal;
            out["disturbance_extent_radius_diameters"] = d->extentRadius;
            out["disturbance_disk_radius_diameters"] = d->diskRadius;
            nlohmann::json ladder = nlohmann::json::array();
            std::size_t needed = 0;
            for (const scene::BenchLocalRegion& r : d->ladder) {
                ladder.push_back({{"radius_diameters", r.radius},
                                  {"active_particles", r.active},
                                  {"cycles", r.cycles},
                                  {"whole_disk_max_ratio", r.wholeRatio},
                                  {"particles_over_tolerance", r.over}});
                if (needed == 0 && r.wholeRatio <= d->tolerance) needed = r.active;
            }
            out["local_relaxation_ladder"] = ladder;
            // The smallest ball whose local relaxation met the criterion on the whole disk.
            out["local_relaxation_needed_particles"] = needed;
        }
        out["bond_evals_per_s"] = evals1;
        out["bond_evals_per_s_2threads"] = evals2;
        out["particle_steps_per_s"] = steps1;
        out["particle_steps_per_s_2threads"] = b.throughput.at(1).particleStepsPerSecond;
        out["speedup_2threads"] = evals2 / evals1;
        out["ratio_vs_lammps_bpm_bond_evals"] = evals1 / kLammpsBondEvalsPerSecond;
        out["ratio_vs_lammps_bpm_particle_steps"] = steps1 / kLammpsParticleStepsPerSecond;
        std::cout << "  two-thread speed-up " << evals2 / evals1 << "x; vs LAMMPS bpm/rotational "
                  << evals1 / kLammpsBondEvalsPerSecond << "x bond evals, "
                  << steps1 / kLammpsParticleStepsPerSecond << "x particle-steps\n";
        if (!o.jsonPath.empty()) {
            std::ofstream f(o.jsonPath);
            f << out.dump(2) << "\n";
        }
        return 0;
    });
}

}  // namespace agedem::app
