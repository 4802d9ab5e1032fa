#include <agedem/engine/PackingCache.hpp>
#include <agedem/engine/Simulation.hpp>
#include <agedem/scene/Bench.hpp>

#include "Packings.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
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

Assembly buildAssembly(std::size_t particles, std::uint64_t seed, int threads,
                       double friction) {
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
    // Repeated benches of one size reuse the packing (AGEDEM_PACKING_CACHE).
    const PackingResult pack = generatePackingCached(ps, packingCacheDir(""));
    a.packSeconds = secondsSince(t0);
    loadPacking(pack, a.sim.particles(), 2650);
    BondMaterial bm;
    StrengthDistribution sd;
    sd.tensileMean = sd.shearMean = 10e9;
    sd.tensileStdDev = sd.shearStdDev = 0.0;
    sd.seed = seed;
    a.sim.bondNeighbours(bm, pack.stats.gapTolerance, sd);
    ContactMaterial cm;
    cm.friction = friction;
    a.sim.enableContacts(cm);
    Wall bottom;
    bottom.point = Vec3(0, 0, 0);
    a.sim.addWall(bottom, cm);
    double top = 0.0;
    for (std::size_t p = 0; p < pack.positions.size(); ++p)
        top = std::max(top, pack.positions[p].z() + pack.radii[p]);
    Wall lid;
    lid.point = Vec3(0, 0, top);
    lid.normal = -Vec3::UnitZ();
    a.sim.addWall(lid, cm);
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

/// The most loaded bond (largest sigma), the one the after-failure comparisons break.
BondIndex mostLoadedBond(const Simulation& sim) {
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
    return worst;
}

/// The same failure to the size-independent criterion, from one tight equilibrium: implicit
/// solve against damped global relaxation.
BenchAfterFailure compareAfterFailure(const Simulation& loaded, BondIndex worst, double ratio,
                                      bool tightReference) {
    BenchAfterFailure out;
    RelaxSettings tight;
    tight.maxCycles = 200000;
    tight.kind = RatioKind::Max;
    tight.ratio = ratio;
    tight.checkInterval = 25;
    tight.method = EquilibriumMethod::Implicit;
    Simulation implicit = loaded.clone();
    auto t0 = Clock::now();
    out.implicitSetup = implicit.relax(tight);
    out.implicitSetupSeconds = secondsSince(t0);
    Simulation global = implicit.clone();
    const double before = implicit.wall(1).point.z();
    implicit.breakBond(worst, FailureCause::StressCorrosion);
    t0 = Clock::now();
    out.implicit = implicit.relax(tight);
    out.implicitSeconds = secondsSince(t0);
    global.breakBond(worst, FailureCause::StressCorrosion);
    tight.method = EquilibriumMethod::DampedRelaxation;
    t0 = Clock::now();
    out.global = global.relax(tight);
    out.globalSeconds = secondsSince(t0);
    const double zi = implicit.wall(1).point.z(), zg = global.wall(1).point.z();
    out.errorOfMove = std::abs(zi - zg) / std::abs(zg - before);
    out.errorOfPosition = std::abs(zi - zg) / std::abs(zg);
    if (tightReference) {
        // Damped relaxation continued far below the criterion, platen force included: the
        // equilibrium both methods approximate, so each one's own error can be read off.
        Simulation reference = global.clone();
        ServoSettings servo = reference.servo();
        servo.tolerance = 1e-9;
        reference.enableServo(servo);
        tight.ratio = 1e-3 * ratio;
        const RelaxResult rr = reference.relax(tight);
        if (!rr.converged) throw ParameterError("bench: tight reference: " + rr.message);
        const double zr = reference.wall(1).point.z(), move = std::abs(zr - before);
        out.implicitErrorOfMove = std::abs(zi - zr) / move;
        out.globalErrorOfMove = std::abs(zg - zr) / move;
    }
    return out;
}

}  // namespace

BenchReport runBench(const BenchSettings& o) {
    if (o.particles < 1000 || o.repeats < 1)
        throw ParameterError("bench: particles must be >= 1000 and repeats >= 1");
    BenchReport out;
    for (int threads : {1, 2}) {
        Assembly a = buildAssembly(o.particles, o.seed, threads, ContactMaterial{}.friction);
        Simulation& sim = a.sim;
        sim.setup();
        const double nb = static_cast<double>(sim.bonds()->activeCount());
        const double np = static_cast<double>(sim.particles().size());
        if (threads == 1) {
            out.particles = sim.particles().size();
            out.bonds = sim.bonds()->activeCount();
            out.packingSeconds = a.packSeconds;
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
        BenchThroughput t;
        t.threads = threads;
        t.forceSeconds = median(tForce);
        t.cycleSeconds = median(tCycle);
        t.bondEvalsPerSecond = nb / t.forceSeconds;
        t.particleStepsPerSecond = np / t.cycleSeconds;
        out.throughput.push_back(t);
        if (threads == 1) {
            // Full relaxation from load application, then one failure and re-equilibration.
            RelaxSettings rs;
            rs.ratio = 1e-4;
            rs.maxCycles = 200000;
            auto t0 = Clock::now();
            out.loadApplication = sim.relax(rs);
            out.loadApplicationSeconds = secondsSince(t0);
            // Break the most loaded bond and re-equilibrate (the event clock's unit of work).
            const BondIndex worst = mostLoadedBond(sim);
            out.equilibriumRatio = 1e-4;
            const BenchAfterFailure f =
                compareAfterFailure(sim, worst, out.equilibriumRatio, false);
            out.implicitSetup = f.implicitSetup;
            out.implicitSetupSeconds = f.implicitSetupSeconds;
            out.afterFailureImplicit = f.implicit;
            out.afterFailureImplicitSeconds = f.implicitSeconds;
            out.afterFailureGlobal = f.global;
            out.afterFailureGlobalSeconds = f.globalSeconds;
            out.equilibriumErrorOfMove = f.errorOfMove;
            out.equilibriumErrorOfPosition = f.errorOfPosition;
            if (o.frictionless) {
                // The same comparison at equal physics: without friction the equilibrium is
                // unique (docs/physics.md, "Implicit equilibrium", uniqueness), so what is left
                // of the difference is solver error, not path dependence.
                Assembly b = buildAssembly(o.particles, o.seed, 1, 0.0);
                b.sim.setup();
                const RelaxResult load = b.sim.relax(rs);
                if (!load.converged)
                    throw ParameterError("bench: frictionless load application: " + load.message);
                out.frictionless = compareAfterFailure(b.sim, mostLoadedBond(b.sim),
                                                       out.equilibriumRatio, true);
            }

            sim.breakBond(worst, FailureCause::StressCorrosion);
            t0 = Clock::now();
            out.afterFailure = sim.relax(rs);
            out.afterFailureSeconds = secondsSince(t0);
        }
    }
    return out;
}

}  // namespace agedem::scene
