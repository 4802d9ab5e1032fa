#include <agedem/engine/Packing.hpp>
#include <agedem/engine/Simulation.hpp>
#include <agedem/scene/Bench.hpp>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <vector>

namespace agedem::scene {

using namespace agedem::engine;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// A bonded, servo-loaded disk like the paper's contact disk (scaled to `particles`).
struct Assembly {
    Simulation sim;
    double packSeconds = 0.0;
};

Assembly buildAssembly(std::size_t particles, std::uint64_t seed, int threads) {
    Assembly a;
    const double r = 0.36e-6;
    // Cylinder 6 um thick whose radius gives ~particles at porosity 0.38.
    const double solid = static_cast<double>(particles) * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double h = 6e-6;
    const double R = std::sqrt(solid / 0.62 / (std::numbers::pi * h));
    PackingSpec ps;
    ps.domain = CylinderDomain{Vec3(0, 0, 0.5 * h), R, h};
    ps.radius = RadiusField::uniform(r, 0.25);
    ps.count = particles;
    ps.seed = seed;
    const auto t0 = Clock::now();
    const PackingResult pack = generatePacking(ps);
    a.packSeconds = secondsSince(t0);
    loadPacking(pack, a.sim.particles(), 2650);
    BondMaterial bm;
    StrengthDistribution sd;
    sd.tensileMean = sd.shearMean = 10e9;
    sd.tensileStdDev = sd.shearStdDev = 0.0;
    sd.seed = seed;
    a.sim.bondNeighbours(bm, pack.stats.gapTolerance, sd);
    a.sim.enableContacts(ContactMaterial{});
    Wall bottom;
    bottom.point = Vec3(0, 0, 0);
    a.sim.addWall(bottom, ContactMaterial{});
    double top = 0.0;
    for (std::size_t p = 0; p < pack.positions.size(); ++p)
        top = std::max(top, pack.positions[p].z() + pack.radii[p]);
    Wall lid;
    lid.point = Vec3(0, 0, top);
    lid.normal = -Vec3::UnitZ();
    a.sim.addWall(lid, ContactMaterial{});
    ServoSettings s;
    s.wall = 1;
    s.targetForce = 1222e6 * std::numbers::pi * R * R * 0.5;  // about half the paper's sigma_rr
    s.maxSpeed = 1e-3 * r;
    s.tolerance = 1e-3;
    a.sim.enableServo(s);
    IntegratorSettings is;
    is.threads = threads;
    a.sim.setIntegrator(is);
    return a;
}

}  // namespace

int runBench(const BenchOptions& o) {
    if (o.particles < 1000 || o.repeats < 1) {
        std::cerr << "agedem bench: --particles must be >= 1000 and --repeats >= 1\n";
        return 2;
    }
    nlohmann::json out;
    std::cout << "agedem bench: bonded disk of ~" << o.particles << " particles\n";
    double evals1 = 0.0, evals2 = 0.0, steps1 = 0.0, steps2 = 0.0;
    for (int threads : {1, 2}) {
        Assembly a = buildAssembly(o.particles, o.seed, threads);
        Simulation& sim = a.sim;
        sim.setup();
        const double nb = static_cast<double>(sim.bonds()->activeCount());
        const double np = static_cast<double>(sim.particles().size());
        if (threads == 1) {
            out["particles"] = sim.particles().size();
            out["bonds"] = sim.bonds()->activeCount();
            out["packing_s"] = a.packSeconds;
            std::cout << "  " << sim.particles().size() << " particles, "
                      << sim.bonds()->activeCount() << " bonds, packing " << a.packSeconds << " s"
                      << std::endl;
        }
        // Force evaluation: all forces (bonds, contacts, walls, gather), no motion.
        std::vector<double> tForce, tCycle;
        const int reps = 50;
        for (int r = 0; r < o.repeats; ++r) {
            auto t0 = Clock::now();
            for (int k = 0; k < reps; ++k) sim.computeForces();
            tForce.push_back(secondsSince(t0) / reps);
            t0 = Clock::now();
            for (int k = 0; k < reps; ++k) sim.cycle();
            tCycle.push_back(secondsSince(t0) / reps);
        }
        const double bondEvals = nb / median(tForce);
        const double particleSteps = np / median(tCycle);
        (threads == 1 ? evals1 : evals2) = bondEvals;
        (threads == 1 ? steps1 : steps2) = particleSteps;
        std::cout << "  threads " << threads << ": force evaluation " << median(tForce) * 1e3
                  << " ms (" << bondEvals / 1e6 << " M bond evals/s incl. contacts and gather), "
                  << "cycle " << median(tCycle) * 1e3 << " ms (" << particleSteps / 1e6
                  << " M particle-steps/s)" << std::endl;
        if (threads == 1) {
            // Full relaxation from load application, then one failure and re-equilibration.
            RelaxSettings rs;
            rs.ratio = 1e-4;
            rs.maxCycles = 200000;
            auto t0 = Clock::now();
            const RelaxResult first = sim.relax(rs);
            const double firstS = secondsSince(t0);
            std::cout << "  load application: " << first.cycles << " cycles, " << firstS * 1e3
                      << " ms, " << (first.converged ? "converged" : first.message) << std::endl;
            // Break the most loaded bond and re-equilibrate (the event clock's unit of work).
            const BondStore& bs = *sim.bonds();
            BondIndex worst = 0;
            double worstSigma = -1e300;
            for (std::size_t b = 0; b < bs.size(); ++b) {
                if (!bs.isActive(static_cast<BondIndex>(b))) continue;
                const double s = sim.bondStress(static_cast<BondIndex>(b)).sigma;
                if (s > worstSigma) {
                    worstSigma = s;
                    worst = static_cast<BondIndex>(b);
                }
            }
            sim.breakBond(worst, FailureCause::StressCorrosion);
            t0 = Clock::now();
            const RelaxResult after = sim.relax(rs);
            const double afterMs = secondsSince(t0) * 1e3;
            std::cout << "  re-equilibration after one bond failure: " << after.cycles
                      << " cycles, " << afterMs << " ms ("
                      << (after.converged ? "converged" : after.message) << ")" << std::endl;
            out["relax_load_cycles"] = first.cycles;
            out["relax_load_ms"] = firstS * 1e3;
            out["relax_after_failure_cycles"] = after.cycles;
            out["relax_after_failure_ms"] = afterMs;
        }
    }
    out["bond_evals_per_s"] = evals1;
    out["bond_evals_per_s_2threads"] = evals2;
    out["particle_steps_per_s"] = steps1;
    out["particle_steps_per_s_2threads"] = steps2;
    out["speedup_2threads"] = evals2 / evals1;
    // LAMMPS bpm/rotational anchor (peers.md section 9): 4.4 M bond evals/s, 0.75 M steps/s.
    out["ratio_vs_lammps_bpm_bond_evals"] = evals1 / 4.4e6;
    out["ratio_vs_lammps_bpm_particle_steps"] = steps1 / 0.75e6;
    std::cout << "  two-thread speed-up " << evals2 / evals1 << "x; vs LAMMPS bpm/rotational "
              << evals1 / 4.4e6 << "x bond evals, " << steps1 / 0.75e6 << "x particle-steps\n";
    if (!o.jsonPath.empty()) {
        std::ofstream f(o.jsonPath);
        f << out.dump(2) << "\n";
    }
    return 0;
}

}  // namespace agedem::scene
