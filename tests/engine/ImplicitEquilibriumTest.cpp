// The implicit quasi-static solver against damped relaxation: same equilibrium (platen position,
// bond stresses, which bonds break), at a fraction of the cost.
#include <agedem/test/Blocks.hpp>

#include <agedem/engine/Simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace agedem::engine;
using agedem::test::addServoPlatens;
using agedem::test::buildBondedBlock;

namespace {

constexpr double kR = 1e-5;

/// A jittered bonded block under a servo lid, relaxed to a tight equilibrium by damped cycling.
Simulation loadedBlock(int n, double force, bool contacts, double friction) {
    Simulation sim;
    buildBondedBlock(sim, n, n, n, kR, 11, {.contacts = contacts});
    addServoPlatens(sim, kR, force, friction);
    ServoSettings servo = sim.servo();
    servo.tolerance = 1e-9;  // the reference must be converged in the platen force too
    sim.enableServo(servo);
    return sim;
}

RelaxSettings tight(EquilibriumMethod m, double ratio) {
    RelaxSettings s;
    s.kind = RatioKind::Max;
    s.ratio = ratio;
    s.maxCycles = 400000;
    s.checkInterval = 50;
    s.method = m;
    return s;
}

double lidPosition(const Simulation& sim) {
    return sim.wall(1).point.z();
}

}  // namespace

TEST(ImplicitEquilibrium, AfterAFailureMatchesTightDampedRelaxation) {
    // friction 0 and no particle contacts: an elastic bond network on frictionless platens,
    // whose equilibrium is unique, so both methods must find the same one. With friction the
    // equilibrium depends on the path (which contacts slide, and how far, differs between the
    // damped pseudo-dynamics and Newton's straight path), so only agreement to that physical
    // spread can be asked for: a few per cent of the response to the failure.
    for (const double friction : {0.0, 0.5}) {
        Simulation base = loadedBlock(6, 0.05, friction > 0.0, friction);
        const RelaxResult r0 = base.relax(tight(EquilibriumMethod::DampedRelaxation, 1e-8));
        ASSERT_TRUE(r0.converged) << r0.message;
        // Break the most loaded bond in two copies of the same equilibrium.
        const BondStore& bs = *base.bonds();
        BondIndex worst = 0;
        for (std::size_t b = 0; b < bs.size(); ++b)
            if (base.bondStress(static_cast<BondIndex>(b)).sigma > base.bondStress(worst).sigma)
                worst = static_cast<BondIndex>(b);
        Simulation damped = base.clone(), implicit = base.clone();
        damped.breakBond(worst, FailureCause::StressCorrosion);
        implicit.breakBond(worst, FailureCause::StressCorrosion);
        const RelaxResult rd = damped.relax(tight(EquilibriumMethod::DampedRelaxation, 1e-8));
        const RelaxResult ri = implicit.relax(tight(EquilibriumMethod::Implicit, 1e-8));
        ASSERT_TRUE(rd.converged && ri.converged) << rd.message << " / " << ri.message;
        EXPECT_EQ(ri.cycles, 0) << "the implicit solve needed the damped fallback";
        const double moveD = lidPosition(damped) - lidPosition(base);
        const double moveI = lidPosition(implicit) - lidPosition(base);
        double difference = 0.0, change = 0.0;
        for (std::size_t b = 0; b < bs.size(); ++b) {
            if (!damped.bonds()->isActive(static_cast<BondIndex>(b))) continue;
            const double s0 = base.bondStress(static_cast<BondIndex>(b)).sigma;
            const double sd = damped.bondStress(static_cast<BondIndex>(b)).sigma;
            const double si = implicit.bondStress(static_cast<BondIndex>(b)).sigma;
            difference = std::max(difference, std::abs(sd - si));
            change = std::max(change, std::abs(sd - s0));
        }
        const double tol = friction == 0.0 ? 1e-3 : 0.1;
        EXPECT_NEAR(moveI, moveD, tol * std::abs(moveD)) << "friction " << friction;
        EXPECT_LT(difference, tol * change) << "friction " << friction;
        EXPECT_LT(ri.iterations, 20);
    }
}

TEST(ImplicitEquilibrium, CascadeBreaksBondsOnlyAtEquilibriaAndLogsThem) {
    // A weak block under a load it cannot carry intact: bonds break in a cascade of equilibria,
    // each logged once as tension or shear, and the end state is an equilibrium.
    Simulation sim;
    buildBondedBlock(sim, 5, 5, 5, kR, 3, {.contacts = false});
    addServoPlatens(sim, kR, 0.05, 0.0);
    RelaxSettings s = tight(EquilibriumMethod::DampedRelaxation, 1e-6);
    ASSERT_TRUE(sim.relax(s).converged);
    BondStore& bs = *sim.bonds();
    double top = 0.0;
    for (std::size_t b = 0; b < bs.size(); ++b)
        top = std::max(top, sim.bondStress(static_cast<BondIndex>(b)).sigma);
    for (std::size_t b = 0; b < bs.size(); ++b) bs.sigmaC[b] = 0.7 * top + 1e3 * double(b % 7);
    s.method = EquilibriumMethod::Implicit;
    const RelaxResult r = sim.relax(s);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_GT(r.failures, 1u);
    EXPECT_EQ(r.failures, sim.failures().size());
    for (const auto& f : sim.failures())
        EXPECT_TRUE(f.cause == FailureCause::Tension || f.cause == FailureCause::Shear);
    for (std::size_t b = 0; b < bs.size(); ++b) {
        if (bs.isActive(static_cast<BondIndex>(b))) {
            EXPECT_LT(sim.bondStress(static_cast<BondIndex>(b)).sigma, bs.sigmaC[b]);
        }
    }
    // Re-solving the end state finds nothing to do.
    const RelaxResult again = sim.relax(s);
    EXPECT_TRUE(again.converged);
    EXPECT_EQ(again.iterations, 0);
}

TEST(ImplicitEquilibrium, ParticleThatLosesItsLastBondStaysFinite) {
    // A particle held by one bond under a constant load: breaking the bond leaves it with no
    // load path. The solve must report it (or fall back) and never produce NaN.
    Simulation sim;
    sim.particles().add(Vec3(0, 0, 0), kR, 2650);
    sim.particles().add(Vec3(2 * kR, 0, 0), kR, 2650);
    sim.particles().fixed()[0] = 1;
    sim.addBond(0, 1, BondMaterial{}, 1e12, 1e12);
    sim.applyLoad(1, Vec3(1e-4, 0, 0));
    RelaxSettings s = tight(EquilibriumMethod::Implicit, 1e-9);
    s.maxCycles = 2000;
    ASSERT_TRUE(sim.relax(s).converged);
    sim.breakBond(0, FailureCause::StressCorrosion);
    const RelaxResult r = sim.relax(s);
    EXPECT_FALSE(r.converged);
    EXPECT_FALSE(r.message.empty());
    EXPECT_TRUE(std::isfinite(sim.particles().position()[1].x()));
}

TEST(ImplicitEquilibrium, CloneContinuesBitForBit) {
    Simulation a = loadedBlock(4, 0.02, true, 0.5);
    RelaxSettings s = tight(EquilibriumMethod::Implicit, 1e-8);
    ASSERT_TRUE(a.relax(s).converged);
    Simulation b = a.clone();  // the factor is copied with the state
    for (Simulation* sim : {&a, &b}) {
        sim->breakBond(3, FailureCause::StressCorrosion);
        ASSERT_TRUE(sim->relax(s).converged);
    }
    EXPECT_EQ(a.stateHash(), b.stateHash());
}

TEST(ImplicitEquilibrium, LaterFailuresReuseTheFactor) {
    // Cost follows the disturbance (docs/physics.md, "Implicit equilibrium"): once factored, a
    // failure is absorbed by rank updates of the factor, never by a global refactorization,
    // and the equilibrium still agrees with tight damped relaxation (frictionless: unique).
    Simulation sim = loadedBlock(6, 0.05, false, 0.0);
    ASSERT_TRUE(sim.relax(tight(EquilibriumMethod::DampedRelaxation, 1e-8)).converged);
    auto mostLoaded = [](const Simulation& s) {
        const BondStore& bs = *s.bonds();
        BondIndex worst = 0;
        double top = -1e300;
        for (std::size_t b = 0; b < bs.size(); ++b) {
            if (!bs.isActive(static_cast<BondIndex>(b))) continue;
            const double sigma = s.bondStress(static_cast<BondIndex>(b)).sigma;
            if (sigma > top) {
                top = sigma;
                worst = static_cast<BondIndex>(b);
            }
        }
        return worst;
    };
    sim.breakBond(mostLoaded(sim), FailureCause::StressCorrosion);
    const RelaxResult first = sim.relax(tight(EquilibriumMethod::Implicit, 1e-8));
    ASSERT_TRUE(first.converged) << first.message;
    EXPECT_EQ(first.factorizations, 1);
    for (int event = 0; event < 3; ++event) {
        const BondIndex b = mostLoaded(sim);
        Simulation damped = sim.clone();
        const double before = lidPosition(sim);
        sim.breakBond(b, FailureCause::StressCorrosion);
        damped.breakBond(b, FailureCause::StressCorrosion);
        const RelaxResult ri = sim.relax(tight(EquilibriumMethod::Implicit, 1e-8));
        const RelaxResult rd = damped.relax(tight(EquilibriumMethod::DampedRelaxation, 1e-8));
        ASSERT_TRUE(ri.converged && rd.converged) << ri.message << " / " << rd.message;
        EXPECT_EQ(ri.cycles, 0) << "event " << event << " needed the damped fallback";
        EXPECT_EQ(ri.factorizations, 0) << "event " << event;
        const double moveD = lidPosition(damped) - before;
        EXPECT_NEAR(lidPosition(sim) - before, moveD, 1e-3 * std::abs(moveD)) << "event " << event;
    }
}

TEST(ImplicitEquilibrium, AChangeTooLargeForRankUpdatesIsRefactored) {
    // Rank updates cost a walk of the elimination tree per mode: when most of the factor is out
    // of date (here a tenth of the bonds broken at once) a fresh factorization is cheaper, and
    // must give the same equilibrium as the updates would (frictionless: unique).
    Simulation sim = loadedBlock(6, 0.05, false, 0.0);
    ASSERT_TRUE(sim.relax(tight(EquilibriumMethod::DampedRelaxation, 1e-8)).converged);
    // A first event factors the stiffness (an equilibrium needs no factor).
    sim.breakBond(0, FailureCause::StressCorrosion);
    const RelaxResult first = sim.relax(tight(EquilibriumMethod::Implicit, 1e-8));
    ASSERT_TRUE(first.converged) << first.message;
    EXPECT_EQ(first.factorizations, 1);
    // Every tenth bond, each of its 6 modes downdated: past the update budget.
    Simulation damped = sim.clone();
    const BondStore& bs = *sim.bonds();
    std::size_t broken = 0;
    for (std::size_t b = 5; b < bs.size(); b += 10) {
        if (!bs.isActive(static_cast<BondIndex>(b))) continue;
        sim.breakBond(static_cast<BondIndex>(b), FailureCause::StressCorrosion);
        damped.breakBond(static_cast<BondIndex>(b), FailureCause::StressCorrosion);
        ++broken;
    }
    ASSERT_GT(6 * broken, 64u);
    const double before = lidPosition(sim);
    const RelaxResult ri = sim.relax(tight(EquilibriumMethod::Implicit, 1e-8));
    const RelaxResult rd = damped.relax(tight(EquilibriumMethod::DampedRelaxation, 1e-8));
    ASSERT_TRUE(ri.converged && rd.converged) << ri.message << " / " << rd.message;
    EXPECT_EQ(ri.cycles, 0) << "needed the damped fallback";
    EXPECT_GE(ri.factorizations, 1);
    const double moveD = lidPosition(damped) - before;
    ASSERT_GT(std::abs(moveD), 0.0);
    EXPECT_NEAR(lidPosition(sim) - before, moveD, 1e-3 * std::abs(moveD));
}
