// Whole-system properties: action = reaction, servo, relaxation, determinism, threads.
#include <agedem/test/Blocks.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace agedem::engine;
using agedem::test::addServoPlatens;
using agedem::test::buildBondedBlock;

TEST(System, InternalForcesAndMomentsCancel) {
    Simulation sim;
    buildBondedBlock(sim, 5, 5, 5, 1e-5, 7,
                     {.jitter = 0.2});  // large jitter: bonds and contacts all loaded
    // Random velocities so that shear, twist and bending all develop.
    PortableRng rng(3);
    for (auto& v : sim.particles().velocity())
        v = 1e-9 * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    for (auto& w : sim.particles().angularVelocity())
        w = 1e-4 * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    IntegratorSettings is;
    is.localDamping = 0.0;
    sim.setIntegrator(is);
    for (int c = 0; c < 20; ++c) sim.cycle();
    Vec3 f = Vec3::Zero(), m = Vec3::Zero();
    double scale = 0.0;
    const auto& ps = sim.particles();
    for (std::size_t p = 0; p < ps.size(); ++p) {
        f += ps.force()[p];
        m += ps.position()[p].cross(ps.force()[p]) + ps.torque()[p];
        scale += ps.force()[p].norm();
    }
    ASSERT_GT(scale, 0.0);
    EXPECT_LT(f.norm(), 1e-12 * scale);
    EXPECT_LT(m.norm(), 1e-12 * scale * 1e-4);  // lever arms ~1e-4 m
}

namespace {
Simulation servoBlock(double target, std::uint64_t seed = 11) {
    Simulation sim;
    const double r = 1e-5;
    buildBondedBlock(sim, 4, 4, 4, r, seed);
    agedem::test::addServoPlatens(sim, r, target);
    return sim;
}
}  // namespace

TEST(Servo, BondedBlockReachesAndHoldsTargetForce) {
    const double target = 0.05;  // N
    Simulation sim = servoBlock(target);
    RelaxSettings rs;
    rs.ratio = 1e-5;
    rs.maxCycles = 200000;
    const auto r = sim.relax(rs);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_LT(std::abs(sim.wallForce(1) - target) / target, 1e-3);
    // The bottom wall carries the same load (static equilibrium of the block).
    EXPECT_NEAR(sim.wallForce(0), target, 2e-3 * target);
    // Holding: more cycles keep the load within tolerance.
    double worst = 0.0;
    for (int c = 0; c < 2000; ++c) {
        sim.cycle();
        worst = std::max(worst, sim.servoError());
    }
    EXPECT_LT(worst, 1e-3);
    // A new target is tracked too.
    sim.setServoTarget(2 * target);
    const auto r2 = sim.relax(rs);
    ASSERT_TRUE(r2.converged) << r2.message;
    EXPECT_LT(std::abs(sim.wallForce(1) - 2 * target) / (2 * target), 1e-3);
}

TEST(Relaxation, ConvergesToRequestedRatio) {
    Simulation sim = servoBlock(0.02);
    for (double ratio : {1e-3, 1e-5}) {
        RelaxSettings rs;
        rs.ratio = ratio;
        rs.maxCycles = 200000;
        const auto r = sim.relax(rs);
        ASSERT_TRUE(r.converged) << r.message;
        EXPECT_LE(r.ratio, ratio);
        const auto d = sim.diagnostics();
        EXPECT_LE(d.meanUnbalancedForce / d.meanInteractionForce, ratio);
    }
}

TEST(Relaxation, ReportsFailureWhenTheSystemCannotEquilibrate) {
    // A servo platen pushing a block that has no support below: the platen force can never
    // reach its target, so relaxation must give up and say so.
    Simulation sim;
    const double r = 1e-5;
    buildBondedBlock(sim, 3, 3, 3, r, 5);
    ContactMaterial wm;
    Wall lid;
    lid.point = Vec3(0, 0, 6 * r);
    lid.normal = -Vec3::UnitZ();
    sim.addWall(lid, wm);
    ServoSettings s;
    s.wall = 0;
    s.targetForce = 0.01;
    s.maxSpeed = 1e-3 * r;
    sim.enableServo(s);
    RelaxSettings rs;
    rs.maxCycles = 3000;
    const auto res = sim.relax(rs);
    EXPECT_FALSE(res.converged);
    EXPECT_NE(res.message.find("did not converge"), std::string::npos) << res.message;
    EXPECT_NE(res.message.find("servo error"), std::string::npos) << res.message;
}

TEST(Relaxation, ReportsARunawayParticleInsteadOfCyclingOn) {
    // A loose particle under a constant load, with nothing to resist it (the hard case of a side
    // carrier cut out of the bond network): no equilibrium exists. The relaxation must say so
    // once the particle has left the model, not spend its whole cycle budget.
    Simulation sim;
    const double r = 1e-5;
    buildBondedBlock(sim, 3, 3, 3, r, 5);
    const auto loose =
        static_cast<ParticleIndex>(sim.particles().add(Vec3(-4.0 * r, 2.0 * r, 2.0 * r), r, 2650));
    sim.applyLoad(loose, Vec3(-1e-3, 0, 0));
    RelaxSettings rs;
    rs.maxCycles = 1000000;
    const auto res = sim.relax(rs);
    EXPECT_FALSE(res.converged);
    EXPECT_NE(res.message.find("runaway: particle " + std::to_string(loose)), std::string::npos)
        << res.message;
    // The message says whether the runaway is a loose particle or part of a bonded fragment,
    // and what drives it: here the applied load alone, touching nothing.
    EXPECT_NE(
        res.message.find(", 0 active bonds, force 0.001 N, touching 0 particles and 0 walls)"),
        std::string::npos)
        << res.message;
    EXPECT_EQ(res.message.find("servo platen"), std::string::npos) << "no servo here";
    EXPECT_LT(res.cycles, rs.maxCycles / 10) << "it must stop soon after the particle left";
    // The same block without the load on the loose particle is in equilibrium: the guard does
    // not fire on a quiet model.
    Simulation quiet;
    buildBondedBlock(quiet, 3, 3, 3, r, 5);
    quiet.particles().add(Vec3(-4.0 * r, 2.0 * r, 2.0 * r), r, 2650);
    quiet.applyLoad(0, Vec3(0, 0, 1e-4));
    quiet.applyLoad(18, Vec3(0, 0, -1e-4));  // collinear with particle 0: self-balanced
    const auto ok = quiet.relax(rs);
    EXPECT_TRUE(ok.converged) << ok.message;
}

TEST(Relaxation, ReportsFailureWithAnUnstableStep) {
    // Physical masses with a step far above the critical one: relax must report that it did not
    // converge (as instability or as non-convergence), never return "converged".
    Simulation sim;
    buildBondedBlock(sim, 3, 3, 3, 1e-5, 5);
    sim.applyLoad(0, Vec3(1e-3, 0, 0));
    IntegratorSettings is;
    is.densityScaling = false;
    is.dt = 1e-6;  // the critical step is ~1e-9 s
    is.localDamping = 0.0;
    sim.setIntegrator(is);
    RelaxSettings rs;
    rs.maxCycles = 20000;
    const auto res = sim.relax(rs);
    EXPECT_FALSE(res.converged);
    const bool reported = res.message.find("instability") != std::string::npos ||
                          res.message.find("did not converge") != std::string::npos ||
                          res.message.find("runaway") != std::string::npos;
    EXPECT_TRUE(reported) << res.message;
}

TEST(Determinism, SameSeedSameHashAndThreadCountIndependent) {
    auto run = [](std::uint64_t seed, int threads) {
        Simulation sim;
        buildBondedBlock(sim, 18, 18, 18, 1e-5, seed,
                         {.jitter = 0.2});  // > 4096 bonds: parallel path
        IntegratorSettings is;
        is.threads = threads;
        sim.setIntegrator(is);
        for (int c = 0; c < 30; ++c) sim.cycle();
        return sim.stateHash();
    };
    const auto a = run(42, 1);
    EXPECT_EQ(a, run(42, 1));
    EXPECT_EQ(a, run(42, 2));
    EXPECT_NE(a, run(43, 1));
}

TEST(Determinism, ALoadedBlockAboveTheParallelThresholdRelaxesTheSameOnOneAndTwoThreads) {
    // Above the threshold every per-particle pass of a cycle (zeroing the sums, the unbalanced
    // load, the Verlet skin test) is split between the threads; the split must not change a
    // bit, also when the skin test decides a neighbour rebuild and a servo platen moves.
    auto run = [](int threads, bool platens) {
        Simulation sim;
        buildBondedBlock(sim, 18, 18, 18, 1e-5, 7, {.jitter = 0.2});
        if (platens) addServoPlatens(sim, 1e-5, 0.5);
        IntegratorSettings is;
        is.threads = threads;
        sim.setIntegrator(is);
        RelaxSettings rs;
        rs.maxCycles = 1500;
        const RelaxResult r = sim.relax(rs);
        return std::pair{sim.stateHash(), r.neighbourRebuilds};
    };
    // Without walls only the particles' own moves can trip the skin test, so a rebuild here
    // shows that the threaded maximum saw them.
    const auto free = run(1, false);
    ASSERT_GT(free.second, 0u) << "no rebuild from the particles' moves: the skin test missed them";
    EXPECT_EQ(free, run(2, false));
    const auto loaded = run(1, true);
    ASSERT_GT(loaded.second, 0u);
    EXPECT_EQ(loaded, run(2, true));
}

TEST(BadInput, EngineRejectsImpossibleParameters) {
    Simulation sim;
    auto expectMessage = [](auto&& fn, const std::string& key) {
        try {
            fn();
            FAIL() << "no exception for " << key;
        } catch (const ParameterError& e) {
            EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
        }
    };
    expectMessage([&] { sim.particles().add(Vec3::Zero(), -1.0, 2650); }, "particle.radius");
    expectMessage([&] { sim.particles().add(Vec3::Zero(), 1.0, 0.0); }, "particle.density");
    sim.particles().add(Vec3::Zero(), 1e-5, 2650);
    sim.particles().add(Vec3(2e-5, 0, 0), 1e-5, 2650);
    BondMaterial bad;
    bad.stiffnessRatio = 0.0;
    expectMessage([&] { sim.addBond(0, 1, bad, 1e8, 1e8); }, "bond.stiffnessRatio");
    expectMessage([&] { sim.addBond(0, 5, BondMaterial{}, 1e8, 1e8); }, "bond.particles");
    expectMessage([&] { sim.addBond(0, 1, BondMaterial{}, -1.0, 1e8); }, "bond.tensileStrength");
    ContactMaterial cm;
    cm.friction = -0.1;
    expectMessage([&] { sim.enableContacts(cm); }, "contact.friction");
    expectMessage([&] { sim.enableServo(ServoSettings{}); }, "servo.wall");
    IntegratorSettings is;
    is.localDamping = 1.0;
    expectMessage([&] { sim.setIntegrator(is); }, "integrator.localDamping");
    RelaxSettings rs;
    rs.ratio = 0.0;
    expectMessage([&] { sim.relax(rs); }, "relax.ratio");
}

TEST(Composition, OnlyRequestedEffectsExistAndAbsentOnesCostNothing) {
    // A bonded chain with nothing else: no contact list, no walls, no servo.
    Simulation bare;
    for (int k = 0; k < 50; ++k) bare.particles().add(Vec3(2e-5 * k, 0, 0), 1e-5, 2650);
    for (int k = 0; k + 1 < 50; ++k)
        bare.addBond(static_cast<ParticleIndex>(k), static_cast<ParticleIndex>(k + 1),
                     BondMaterial{}, 1e12, 1e12);
    bare.setup();
    EXPECT_EQ(bare.effects(), std::vector<std::string>{"bonds"});
    EXPECT_TRUE(bare.contactRecords().empty());
    // The same chain with contacts and a wall lists them, in evaluation order.
    Simulation full;
    buildBondedBlock(full, 2, 2, 2, 1e-5, 1);
    full.addWall(Wall{}, ContactMaterial{});
    full.setGravity(Vec3(0, 0, -9.81));
    EXPECT_EQ(full.effects(), (std::vector<std::string>{"bonds", "contacts", "walls", "gravity"}));
}

TEST(ParticleStore, RemoveIfKeepsOrderAndStableIds) {
    // Carving removes particles before bonding: survivors keep their order and stable ids.
    ParticleStore ps;
    for (int k = 0; k < 6; ++k) ps.add(Vec3(k, 0, 0), 0.1 * (k + 1), 2650);
    const auto map = ps.removeIf({true, false, true, false, false, true});
    ASSERT_EQ(ps.size(), 3u);
    EXPECT_EQ(map[0], ParticleStore::kRemoved);
    EXPECT_EQ(map[1], 0u);
    EXPECT_EQ(map[3], 1u);
    EXPECT_EQ(map[4], 2u);
    EXPECT_EQ(ps.id(), (std::vector<ParticleId>{1, 3, 4}));
    EXPECT_DOUBLE_EQ(ps.position()[2].x(), 4.0);
    EXPECT_DOUBLE_EQ(ps.radius()[1], 0.4);
    EXPECT_EQ(ps.indexOf(3), 1u);
    EXPECT_EQ(ps.indexOf(2), ParticleStore::kRemoved);
    EXPECT_THROW(ps.removeIf({true}), ParameterError);
}
