#include <agedem/engine/PackingCache.hpp>
#include <agedem/engine/Simulation.hpp>
#include <agedem/scene/Bench.hpp>

#include "Packings.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

Assembly buildAssembly(std::size_t particles, std::uint64_t seed, int threads, double friction) {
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
    Simulation viscous = implicit.clone();
    {
        IntegratorSettings is = viscous.integrator();
        is.damping = Damping::AdaptiveViscous;
        viscous.setIntegrator(is);
    }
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
    viscous.breakBond(worst, FailureCause::StressCorrosion);
    t0 = Clock::now();
    out.viscous = viscous.relax(tight);
    out.viscousSeconds = secondsSince(t0);
    const double zi = implicit.wall(1).point.z(), zg = global.wall(1).point.z();
    const double zv = viscous.wall(1).point.z();
    out.errorOfMove = std::abs(zi - zg) / std::abs(zg - before);
    out.viscousDifferenceOfMove = std::abs(zv - zg) / std::abs(zg - before);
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
        out.viscousErrorOfMove = std::abs(zv - zr) / move;
    }
    return out;
}

/// Relaxes far below `ratio` with a tight servo: an equilibrium to measure others against.
void relaxTight(Simulation& sim, double ratio) {
    ServoSettings servo = sim.servo();
    servo.tolerance = 1e-9;
    sim.enableServo(servo);
    RelaxSettings tight;
    tight.maxCycles = 400000;
    tight.kind = RatioKind::Max;
    tight.ratio = 1e-3 * ratio;
    tight.checkInterval = 25;
    const RelaxResult r = sim.relax(tight);
    if (!r.converged) throw ParameterError("bench: tight equilibrium: " + r.message);
}

/// Translational diagonal stiffness of every particle (bonds, touching contacts and wall
/// contacts; tangential terms only with friction, where contacts can stick).
std::vector<Eigen::Matrix3d> diagonalStiffness(const Simulation& sim, const ContactMaterial& cm) {
    const ParticleStore& ps = sim.particles();
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    std::vector<Eigen::Matrix3d> k(ps.size(), Eigen::Matrix3d::Zero());
    auto add = [&](std::size_t p, const Vec3& n, double kn, double ks) {
        const Eigen::Matrix3d nn = n * n.transpose();
        k[p] += kn * nn + ks * (Eigen::Matrix3d::Identity() - nn);
    };
    const BondStore& bs = *sim.bonds();
    for (std::size_t b = 0; b < bs.size(); ++b) {
        if (!bs.isActive(static_cast<BondIndex>(b))) continue;
        const double area = std::numbers::pi * bs.radius[b] * bs.radius[b];
        const Vec3 n = (pos[bs.j[b]] - pos[bs.i[b]]).normalized();
        add(bs.i[b], n, bs.knBar[b] * area, bs.ksBar[b] * area);
        add(bs.j[b], n, bs.knBar[b] * area, bs.ksBar[b] * area);
    }
    const double shear = cm.friction > 0.0 ? 1.0 / cm.stiffnessRatio : 0.0;
    for (const ContactRecord& c : sim.contactRecords()) {
        if (c.wall >= 0) {
            const double kn = cm.youngsModulus * std::numbers::pi * rad[c.i];
            add(c.i, sim.wall(static_cast<std::size_t>(c.wall)).normal, kn, shear * kn);
            continue;
        }
        const double rmin = std::min(rad[c.i], rad[c.j]);
        const double kn = cm.youngsModulus * std::numbers::pi * rmin * rmin / (rad[c.i] + rad[c.j]);
        const Vec3 n = (pos[c.j] - pos[c.i]).normalized();
        add(c.i, n, kn, shear * kn);
        add(c.j, n, kn, shear * kn);
    }
    return k;
}

/// x1 - x0 less an in-plane translation and rotation about the centroid, each the median over
/// the bonded particles: a median is not pulled by the failure's own near field, which a
/// least-squares fit would spread over the whole disk. Unbonded particles between frictionless
/// contacts have no unique position and are left out.
std::vector<Vec3> withoutRigidInPlaneMotion(const std::vector<Vec3>& x0,
                                            const std::vector<Vec3>& x1,
                                            const std::vector<std::uint8_t>& bonded) {
    const std::size_t n = x0.size();
    auto medianOf = [](std::vector<double> v) {
        const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
        std::nth_element(v.begin(), mid, v.end());
        return *mid;
    };
    Vec3 c = Vec3::Zero();
    double count = 0.0;
    std::vector<double> tx, ty;
    for (std::size_t p = 0; p < n; ++p) {
        if (!bonded[p]) continue;
        c += x0[p];
        count += 1.0;
        tx.push_back(x1[p].x() - x0[p].x());
        ty.push_back(x1[p].y() - x0[p].y());
    }
    c /= count;
    const Vec3 t(medianOf(tx), medianOf(ty), 0.0);
    // Rotation from the particles far enough from the axis for it to be seen.
    double rmax = 0.0;
    for (std::size_t p = 0; p < n; ++p)
        if (bonded[p]) rmax = std::max(rmax, std::hypot(x0[p].x() - c.x(), x0[p].y() - c.y()));
    std::vector<double> w;
    for (std::size_t p = 0; p < n; ++p) {
        if (!bonded[p]) continue;
        const Vec3 r = x0[p] - c, d = x1[p] - x0[p] - t;
        const double r2 = r.x() * r.x() + r.y() * r.y();
        if (r2 < 0.25 * rmax * rmax) continue;
        w.push_back((r.x() * d.y() - r.y() * d.x()) / r2);
    }
    const double omega = w.empty() ? 0.0 : medianOf(w);
    std::vector<Vec3> out(n);
    for (std::size_t p = 0; p < n; ++p) {
        const Vec3 r = x0[p] - c;
        out[p] = x1[p] - x0[p] - t - omega * Vec3(-r.y(), r.x(), 0.0);
    }
    return out;
}

/// BenchDisturbance of the frictionless disk `loaded` (at a load-application equilibrium):
/// whether a local relaxation could meet the max criterion (docs/physics.md, "Local
/// relaxation").
BenchDisturbance disturbanceOf(const Simulation& loaded, double ratio) {
    const auto t0 = Clock::now();
    BenchDisturbance out;
    out.tolerance = ratio;
    Simulation pre = loaded.clone();
    relaxTight(pre, ratio);
    const BondIndex worst = mostLoadedBond(pre);
    const ParticleStore& ps = pre.particles();
    const std::size_t n = ps.size();
    out.particles = n;
    const std::vector<Vec3> x0 = ps.position();
    const double z0 = pre.wall(1).point.z();
    ContactMaterial cm;
    cm.friction = 0.0;
    const std::vector<Eigen::Matrix3d> k = diagonalStiffness(pre, cm);
    const double meanForce = pre.diagnostics().meanInteractionForce;
    const Vec3 centre = 0.5 * (x0[pre.bonds()->i[worst]] + x0[pre.bonds()->j[worst]]);

    Simulation post = pre.clone();
    post.breakBond(worst, FailureCause::StressCorrosion);
    relaxTight(post, ratio);
    const double z1 = post.wall(1).point.z();
    out.platenMove = z1 - z0;
    // The platen mode: the intact disk's response to a small change of the platen force.
    Simulation mode = pre.clone();
    mode.setServoTarget(pre.servo().targetForce * (1.0 + 1e-3));
    relaxTight(mode, ratio);
    const double z2 = mode.wall(1).point.z();
    const double share = (z1 - z0) / (z2 - z0);

    double rsum = 0.0, xmin = 1e300, xmax = -1e300;
    for (std::size_t p = 0; p < n; ++p) {
        rsum += ps.radius()[p];
        xmin = std::min(xmin, x0[p].x());
        xmax = std::max(xmax, x0[p].x());
    }
    const double diameter = 2.0 * rsum / static_cast<double>(n);
    out.diskRadius = 0.5 * (xmax - xmin) / diameter;
    // Nothing holds the disk sideways (frictionless walls, free rim): its in-plane rigid
    // motions cost no energy and unbalance nothing, so they are removed from both fields.
    std::vector<std::uint8_t> bonded(n, 0);
    const BondStore& bs = *post.bonds();
    for (std::size_t b = 0; b < bs.size(); ++b)
        if (bs.isActive(static_cast<BondIndex>(b))) bonded[bs.i[b]] = bonded[bs.j[b]] = 1;
    const std::vector<Vec3> dx = withoutRigidInPlaneMotion(x0, post.particles().position(), bonded);
    const std::vector<Vec3> dm = withoutRigidInPlaneMotion(x0, mode.particles().position(), bonded);
    for (std::size_t p = 0; p < n; ++p) {
        if (ps.fixed()[p] || !bonded[p]) continue;
        const double total = (k[p] * dx[p]).norm() / meanForce;
        const double local = (k[p] * (dx[p] - share * dm[p])).norm() / meanForce;
        const double dist = (x0[p] - centre).norm() / diameter;
        const auto shell = static_cast<std::size_t>(dist);
        if (out.profile.size() <= shell) {
            out.profile.resize(shell + 1, 0.0);
            out.localProfile.resize(shell + 1, 0.0);
        }
        out.profile[shell] = std::max(out.profile[shell], total);
        out.localProfile[shell] = std::max(out.localProfile[shell], local);
        if (total > ratio) {
            ++out.extent;
            out.extentRadius = std::max(out.extentRadius, dist);
        }
        if (local > ratio) {
            ++out.extentLocal;
            out.extentLocalRadius = std::max(out.extentLocalRadius, dist);
        }
    }
    // The direct test of a local relaxation: relax a ball around the break with everything
    // outside it (platen included) held, then judge the whole disk. Holding uses the fixed
    // flag, whose set-up rebuilds the contact lists; that loses no history without friction.
    Simulation start = pre.clone();
    ServoSettings servo = start.servo();
    servo.tolerance = 1e-3;
    start.enableServo(servo);
    start.breakBond(worst, FailureCause::StressCorrosion);
    RelaxSettings criterion;
    criterion.kind = RatioKind::Max;
    criterion.ratio = ratio;
    criterion.checkInterval = 25;
    criterion.maxCycles = 200000;
    for (const double radius : {4.0, 8.0, 12.0, 16.0, 24.0, 32.0, 40.0, 48.0, 64.0}) {
        Simulation s = start.clone();
        BenchLocalRegion rung;
        rung.radius = radius;
        for (std::size_t p = 0; p < n; ++p) {
            const bool held = (x0[p] - centre).norm() > radius * diameter;
            s.particles().fixed()[p] = held;
            if (!held) {
                ++rung.active;
                continue;
            }
            // A held particle moves with its velocity: it must be at rest to stay put.
            s.particles().velocity()[p].setZero();
            s.particles().angularVelocity()[p].setZero();
        }
        ServoSettings frozen = s.servo();
        frozen.maxSpeed = 1e-300;
        s.enableServo(frozen);
        s.setup();
        const RelaxResult r = s.relax(criterion);
        if (!r.converged) throw ParameterError("bench: local relaxation: " + r.message);
        rung.cycles = r.cycles;
        std::fill(s.particles().fixed().begin(), s.particles().fixed().end(), 0);
        s.setup();
        s.computeForces();
        const Diagnostics dg = s.diagnostics();
        rung.wholeRatio = dg.maxUnbalancedForce / dg.meanInteractionForce;
        for (std::size_t p = 0; p < n; ++p) {
            const double u =
                s.particles().force()[p].norm() + s.particles().torque()[p].norm() / ps.radius()[p];
            if (u > ratio * dg.meanInteractionForce) ++rung.over;
        }
        out.ladder.push_back(rung);
        if (rung.wholeRatio <= ratio || rung.active == n) break;
    }
    out.seconds = secondsSince(t0);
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
            out.afterFailureViscous = f.viscous;
            out.afterFailureViscousSeconds = f.viscousSeconds;
            out.viscousEquilibriumErrorOfMove = f.viscousDifferenceOfMove;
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
                out.frictionless =
                    compareAfterFailure(b.sim, mostLoadedBond(b.sim), out.equilibriumRatio, true);
                out.disturbance = disturbanceOf(b.sim, out.equilibriumRatio);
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
