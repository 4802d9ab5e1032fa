// The alternatives to Cundall local damping (docs/physics.md, "Damping and density scaling"):
// FIRE and adaptive viscous damping each find local damping's equilibrium where it is unique,
// in fewer cycles after a failure on a block, independently of the thread count; FIRE's state
// is kept by a checkpoint (adaptive damping starts afresh in every relaxation: its resume is
// CheckpointScene.AnAdaptiveViscousRunResumedMidwayEndsAsTheUninterruptedRun). Under local
// damping a fragment out of the model's reach stops instead of coasting away.
#include <agedem/test/Blocks.hpp>

#include <agedem/engine/Simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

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

class AlternativeDamping : public ::testing::TestWithParam<Damping> {};

TEST_P(AlternativeDamping, FindsTheSameUniqueEquilibriumAsLocalDampingInFewerCycles) {
    // Load application from rest both ways: the same platen compression, to the path-dependent
    // part (shear and moments are stored incrementally, so the block's free rigid motion on
    // frictionless platens, which the two paths take differently, leaves a part of about 6e-6
    // in the compression, bounded here at 5x that, and 1e-3 of the largest bond stress).
    Simulation local = frictionlessBlock(Damping::Local);
    Simulation other = frictionlessBlock(GetParam());
    const double lid0 = local.wall(1).point.z();
    const RelaxResult l0 = local.relax(tight()), f0 = other.relax(tight());
    ASSERT_TRUE(l0.converged && f0.converged) << l0.message << " / " << f0.message;
    const double compressionL = lid0 - local.wall(1).point.z();
    const double compressionF = lid0 - other.wall(1).point.z();
    EXPECT_NEAR(compressionF, compressionL, 3e-5 * compressionL);
    // The response to the most loaded bond's failure from one equilibrium, both ways: the
    // platen move and every bond stress agree to a small fraction of the response.
    const BondIndex worst = mostLoadedBond(local);
    Simulation viaLocal = local.clone(), viaOther = local.clone();
    IntegratorSettings is = viaOther.integrator();
    is.damping = GetParam();
    viaOther.setIntegrator(is);
    viaLocal.breakBond(worst, FailureCause::StressCorrosion);
    viaOther.breakBond(worst, FailureCause::StressCorrosion);
    const RelaxResult l1 = viaLocal.relax(tight()), f1 = viaOther.relax(tight());
    ASSERT_TRUE(l1.converged && f1.converged) << l1.message << " / " << f1.message;
    std::printf(
        "cycles: load application local %ld, other %ld; after the failure local %ld, "
        "other %ld\n",
        l0.cycles, f0.cycles, l1.cycles, f1.cycles);
    // FIRE keeps momentum along the descent and adaptive damping damps the dominant mode near
    // critically; local damping removes a fixed fraction of energy per oscillation, so on this
    // block both need fewer cycles than it.
    EXPECT_LT(f1.cycles, l1.cycles);
    const double moveL = viaLocal.wall(1).point.z() - local.wall(1).point.z();
    const double moveF = viaOther.wall(1).point.z() - local.wall(1).point.z();
    EXPECT_NEAR(moveF, moveL, 1e-3 * std::abs(moveL));
    double difference = 0.0, change = 0.0;
    for (std::size_t b = 0; b < local.bonds()->size(); ++b) {
        const auto k = static_cast<BondIndex>(b);
        if (!viaLocal.bonds()->isActive(k)) continue;
        difference = std::max(
            difference, std::abs(viaLocal.bondStress(k).sigma - viaOther.bondStress(k).sigma));
        change =
            std::max(change, std::abs(viaLocal.bondStress(k).sigma - local.bondStress(k).sigma));
    }
    EXPECT_LT(difference, 1e-3 * change);
}

TEST_P(AlternativeDamping, OneAndTwoThreadsGiveTheSameState) {
    Simulation one = frictionlessBlock(GetParam(), 1);
    Simulation two = frictionlessBlock(GetParam(), 2);
    RelaxSettings s = tight();
    s.ratio = 1e-5;
    ASSERT_TRUE(one.relax(s).converged);
    ASSERT_TRUE(two.relax(s).converged);
    EXPECT_EQ(one.stateHash(), two.stateHash());
}

INSTANTIATE_TEST_SUITE_P(Dampings, AlternativeDamping,
                         ::testing::Values(Damping::Fire, Damping::AdaptiveViscous),
                         [](const ::testing::TestParamInfo<Damping>& param) {
                             return std::string(param.param == Damping::Fire ? "Fire"
                                                                             : "AdaptiveViscous");
                         });

TEST(FireRelaxation, ACheckpointKeepsTheDampingAndContinuesBitForBit) {
    Simulation sim = frictionlessBlock(Damping::Fire);
    for (int c = 0; c < 120; ++c) sim.cycle();  // mid-descent: FIRE's mixing is not at its start
    std::stringstream buffer;
    sim.saveState(buffer);
    Simulation back = Simulation::loadState(buffer);
    EXPECT_EQ(back.integrator().damping, Damping::Fire);
    for (int c = 0; c < 80; ++c) {
        sim.cycle();
        back.cycle();
    }
    EXPECT_EQ(sim.stateHash(), back.stateHash());
}

namespace {

/// A 5 x 5 x 5 bonded block under a servo lid (centres from x = 0 to 8 r) with one loose particle
/// beside it at x = `x` radii, clear of both platens, moving away from the block at `speed`
/// radii per cycle.
Simulation blockWithLooseParticle(double x, double speed, ParticleIndex& loose) {
    Simulation sim;
    buildBondedBlock(sim, 5, 5, 5, kR, 3);
    loose = sim.particles().add(Vec3(x * kR, 4.0 * kR, 5.0 * kR), kR, 2650);
    sim.particles().velocity()[loose] = Vec3(-speed * kR, 0.0, 0.0);
    addServoPlatens(sim, kR, 0.05);
    return sim;
}

}  // namespace

TEST(LocalDamping, AFragmentOutOfReachOfTheModelStopsInsteadOfCoastingAway) {
    // A fragment with nothing on it keeps its speed under local damping (a fraction of the
    // force). Out of reach of every bonded particle (4 r from the block's face, beyond
    // 2 r_max + skin) it can touch nothing again, so it stops: the relaxation is then bit for
    // bit the one with the fragment still, instead of coasting away and rebuilding the lists.
    ParticleIndex loose = 0;
    Simulation still = blockWithLooseParticle(-4.0, 0.0, loose);
    Simulation moving = blockWithLooseParticle(-4.0, 0.05, loose);
    const Vec3 start = moving.particles().position()[loose];
    RelaxSettings s = tight();
    s.ratio = 1e-6;
    const RelaxResult r0 = still.relax(s), r1 = moving.relax(s);
    ASSERT_TRUE(r0.converged && r1.converged) << r0.message << " / " << r1.message;
    EXPECT_EQ(moving.particles().position()[loose], start);
    EXPECT_EQ(moving.particles().velocity()[loose], Vec3::Zero());
    EXPECT_EQ(r1.cycles, r0.cycles);
    EXPECT_EQ(r1.neighbourRebuilds, r0.neighbourRebuilds);
    EXPECT_EQ(moving.stateHash(), still.stateHash());
    // Coasting at 0.05 r per cycle it would cross half the skin (0.1 r) every other cycle.
    EXPECT_LT(r1.neighbourRebuilds, static_cast<std::size_t>(r1.cycles / 50 + 2));
}

TEST(LocalDamping, AFragmentWithinReachCoastsUntilItLeavesIt) {
    // Within reach (0.1 r from the block's face) a fragment could still meet the model, so it
    // keeps its speed as under plain local damping; it stops once past the reach,
    // 2 r_max + skin (about 2.2 r) beyond the outermost centres, within one step of it.
    ParticleIndex loose = 0;
    Simulation sim = blockWithLooseParticle(-2.1, 0.05, loose);
    RelaxSettings s = tight();
    s.ratio = 1e-6;
    ASSERT_TRUE(sim.relax(s).converged);
    const double x = sim.particles().position()[loose].x() / kR;
    EXPECT_LT(x, -2.2);
    EXPECT_GT(x, -2.35);
    EXPECT_EQ(sim.particles().velocity()[loose], Vec3::Zero());
}

namespace {

/// The block of blockWithLooseParticle with a bonded chain of `members` particles beside it
/// instead: centres at x, x - 2, x - 4 ... radii, moving away from the block at `speed` radii
/// per cycle, member k faster by `kick` k^2, so that the bonds vibrate as well (unevenly along
/// a chain of three, whose middle member has twice the scaled mass).
Simulation blockWithBondedChain(double x, double speed, double kick, ParticleIndex& first,
                                int members = 2) {
    Simulation sim;
    buildBondedBlock(sim, 5, 5, 5, kR, 3);
    BondMaterial m;
    m.youngsModulus = 70e9;
    for (int k = 0; k < members; ++k) {
        const ParticleIndex p =
            sim.particles().add(Vec3((x - 2.0 * k) * kR, 4.0 * kR, 5.0 * kR), kR, 2650);
        sim.particles().velocity()[p] = Vec3(-(speed + kick * k * k) * kR, 0.0, 0.0);
        if (k == 0)
            first = p;
        else
            sim.addBond(p - 1, p, m, 1e12, 1e12);
    }
    addServoPlatens(sim, kR, 0.05);
    return sim;
}

}  // namespace

TEST(LocalDamping, ABondedFragmentOutOfReachSettlesWhereItIs) {
    // A bonded pair that broke away from the model, drifting off with its bond vibrating (the
    // frictionless contact disk's hard case: squeezed out at load application). Its bond
    // forces are never zero, but they cancel: nothing moves the pair as a whole. Out of reach
    // of the block (4 r from its face) it loses its drift and its vibration dies out in place,
    // so the relaxation converges instead of following the pair out of the model.
    ParticleIndex first = 0;
    Simulation sim = blockWithBondedChain(-4.0, 0.05, 0.02, first);
    const Vec3 centre =
        0.5 * (sim.particles().position()[first] + sim.particles().position()[first + 1]);
    RelaxSettings s = tight();
    s.ratio = 1e-6;
    const RelaxResult r = sim.relax(s);
    ASSERT_TRUE(r.converged) << r.message;
    const Vec3 end =
        0.5 * (sim.particles().position()[first] + sim.particles().position()[first + 1]);
    // Equal masses: the pair's centre is where its drift was first taken out, after the one
    // step it made before (the first step moves it by its speed, 0.06 r at most).
    EXPECT_LT((end - centre).norm(), 0.07 * kR);
    // Coasting at 0.05 r per cycle it would cross half the skin every other cycle.
    EXPECT_LT(r.neighbourRebuilds, static_cast<std::size_t>(r.cycles / 50 + 2));
    // The bond came to rest too: its force is within the criterion, not frozen mid-vibration.
    const double bondForce = sim.particles().force()[first].norm();
    EXPECT_LE(bondForce, s.ratio * sim.diagnostics().meanInteractionForce);
}

TEST(LocalDamping, ACheckpointKeepsTheFragmentsAndContinuesBitForBit) {
    // The reach and its fragments are saved with the state (which clusters carry a load is read
    // from the forces when they were found), so a run resumed while a fragment settles goes on
    // exactly as the uninterrupted one.
    ParticleIndex first = 0;
    Simulation sim = blockWithBondedChain(-4.0, 0.05, 0.02, first, 3);
    for (int c = 0; c < 2; ++c) sim.cycle();  // the chain's bonds still vibrating
    std::stringstream buffer;
    sim.saveState(buffer);
    Simulation back = Simulation::loadState(buffer);
    const Vec3 where = sim.particles().position()[first];
    for (int c = 0; c < 200; ++c) {
        sim.cycle();
        back.cycle();
    }
    EXPECT_EQ(sim.stateHash(), back.stateHash());
    EXPECT_LT((back.particles().position()[first] - where).norm(), 0.1 * kR);
}

TEST(LocalDamping, ABondedFragmentWithALoadOnItIsARunawayNotAFragmentAtRest) {
    // The same pair with a load on one member that nothing resists: no equilibrium exists, and
    // taking the drift out would hide that. The relaxation reports the runaway, naming a
    // particle of the pair and its bond.
    ParticleIndex first = 0;
    Simulation sim = blockWithBondedChain(-4.0, 0.0, 0.0, first);
    sim.applyLoad(first, Vec3(-1e-3, 0, 0));
    RelaxSettings s = tight();
    s.maxCycles = 1000000;
    const RelaxResult r = sim.relax(s);
    EXPECT_FALSE(r.converged);
    const bool named =
        r.message.find("runaway: particle " + std::to_string(first)) != std::string::npos ||
        r.message.find("runaway: particle " + std::to_string(first + 1)) != std::string::npos;
    EXPECT_TRUE(named) << r.message;
    EXPECT_NE(r.message.find(", 1 active bonds, force "), std::string::npos) << r.message;
    EXPECT_LT(r.cycles, s.maxCycles / 10) << r.message;
}

TEST(LocalDamping, WithoutDampingAFragmentStillFliesAtItsSpeed) {
    // The stop belongs to local damping, not to the integrator: undamped dynamics keeps a free
    // particle's momentum exactly, in reach of the model or not.
    ParticleIndex loose = 0;
    Simulation sim = blockWithLooseParticle(-4.0, 0.05, loose);
    IntegratorSettings is;
    is.localDamping = 0.0;
    sim.setIntegrator(is);
    const Vec3 start = sim.particles().position()[loose];
    const Vec3 v = sim.particles().velocity()[loose];
    const int steps = 40;
    for (int c = 0; c < steps; ++c) sim.cycle();
    // Density scaling sets the step to 1 s of pseudo-time.
    EXPECT_NEAR((sim.particles().position()[loose] - (start + steps * v)).norm(), 0.0, 1e-12 * kR);
    EXPECT_EQ(sim.particles().velocity()[loose], v);
}
