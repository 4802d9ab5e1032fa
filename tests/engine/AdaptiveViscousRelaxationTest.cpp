// Adaptive viscous relaxation (docs/physics.md, "Damping") against Cundall local damping: the
// same equilibrium where it is unique, fewer cycles after a failure, thread-count independent.
#include <agedem/test/Blocks.hpp>

#include <agedem/engine/Simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace agedem::engine;
using agedem::test::addServoPlatens;
using agedem::test::buildBondedBlock;

namespace {

constexpr double kR = 1e-5;

/// A frictionless bonded block (no particle contacts) under a servo lid: an elastic network on
/// frictionless platens, whose equilibrium is unique whatever the path to it.
Simulation frictionlessBlock(Damping damping, int threads = 1) {
    Simulation sim;
    buildBondedBlock(sim, 6, 6, 6, kR, 11, {.contacts = false});
    addServoPlatens(sim, kR, 0.05, 0.0);
    ServoSettings servo = sim.servo();
    servo.tolerance = 1e-9;
    sim.enableServo(servo);
    IntegratorSettings is;
    is.damping = damping;
    is.threads = threads;
    sim.setIntegrator(is);
    return sim;
}

RelaxSettings tight() {
    RelaxSettings s;
    s.kind = RatioKind::Max;
    s.ratio = 1e-8;
    s.maxCycles = 400000;
    s.checkInterval = 50;
    return s;
}

BondIndex mostLoadedBond(const Simulation& sim) {
    BondIndex worst = 0;
    for (std::size_t b = 0; b < sim.bonds()->size(); ++b)
        if (sim.bondStress(static_cast<BondIndex>(b)).sigma > sim.bondStress(worst).sigma)
            worst = static_cast<BondIndex>(b);
    return worst;
}

}  // namespace

TEST(AdaptiveViscousRelaxation, FindsTheSameUniqueEquilibriumAsLocalDampingInFewerCycles) {
    // Load application from rest both ways: the same platen compression, to the path-dependent
    // part (shear and moments are stored incrementally, so the block's free rigid motion on
    // frictionless platens, which the two paths take differently, leaves a part of about 6e-6
    // in the compression, bounded here at 5x that, and 1e-3 of the largest bond stress).
    Simulation local = frictionlessBlock(Damping::Local);
    Simulation fire = frictionlessBlock(Damping::AdaptiveViscous);
    const double lid0 = local.wall(1).point.z();
    const RelaxResult l0 = local.relax(tight()), f0 = fire.relax(tight());
    ASSERT_TRUE(l0.converged && f0.converged) << l0.message << " / " << f0.message;
    const double compressionL = lid0 - local.wall(1).point.z();
    const double compressionF = lid0 - fire.wall(1).point.z();
    EXPECT_NEAR(compressionF, compressionL, 3e-5 * compressionL);
    // The response to the most loaded bond's failure from one equilibrium, both ways: the
    // platen move and every bond stress agree to a small fraction of the response.
    const BondIndex worst = mostLoadedBond(local);
    Simulation viaLocal = local.clone(), viaFire = local.clone();
    IntegratorSettings is = viaFire.integrator();
    is.damping = Damping::AdaptiveViscous;
    viaFire.setIntegrator(is);
    viaLocal.breakBond(worst, FailureCause::StressCorrosion);
    viaFire.breakBond(worst, FailureCause::StressCorrosion);
    const RelaxResult l1 = viaLocal.relax(tight()), f1 = viaFire.relax(tight());
    ASSERT_TRUE(l1.converged && f1.converged) << l1.message << " / " << f1.message;
    std::printf(
        "cycles: load application local %ld, adaptive viscous %ld; after the failure local %ld, "
        "adaptive viscous %ld\n",
        l0.cycles, f0.cycles, l1.cycles, f1.cycles);
    // Critical damping of the slowest mode left takes its energy out in a fraction of its
    // period; local damping removes a fixed fraction per oscillation, so it needs several.
    EXPECT_LT(f1.cycles, l1.cycles);
    const double moveL = viaLocal.wall(1).point.z() - local.wall(1).point.z();
    const double moveF = viaFire.wall(1).point.z() - local.wall(1).point.z();
    EXPECT_NEAR(moveF, moveL, 1e-3 * std::abs(moveL));
    double difference = 0.0, change = 0.0;
    for (std::size_t b = 0; b < local.bonds()->size(); ++b) {
        const auto k = static_cast<BondIndex>(b);
        if (!viaLocal.bonds()->isActive(k)) continue;
        difference = std::max(difference,
                              std::abs(viaLocal.bondStress(k).sigma - viaFire.bondStress(k).sigma));
        change =
            std::max(change, std::abs(viaLocal.bondStress(k).sigma - local.bondStress(k).sigma));
    }
    EXPECT_LT(difference, 1e-3 * change);
}

TEST(AdaptiveViscousRelaxation, OneAndTwoThreadsGiveTheSameState) {
    Simulation one = frictionlessBlock(Damping::AdaptiveViscous, 1);
    Simulation two = frictionlessBlock(Damping::AdaptiveViscous, 2);
    RelaxSettings s = tight();
    s.ratio = 1e-5;
    ASSERT_TRUE(one.relax(s).converged);
    ASSERT_TRUE(two.relax(s).converged);
    EXPECT_EQ(one.stateHash(), two.stateHash());
}
