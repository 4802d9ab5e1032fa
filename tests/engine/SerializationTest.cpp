// Simulation::saveState / loadState (docs/checkpoints.md, "Simulation state"): continuing a
// loaded copy is bit-for-bit continuing the original, for a scene with every history (bonds,
// contacts, walls, servo) mid-relaxation; bad streams are refused with a message.
#include <agedem/test/Blocks.hpp>

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace agedem::engine {
namespace {

/// A bonded block with contacts between a base and a servo lid, loaded and part-way relaxed
/// (velocities, contact, bond and wall histories all non-zero), with gravity and one load.
Simulation loadedBlock() {
    Simulation sim;
    const double r = 1e-5;
    test::buildBondedBlock(sim, 4, 4, 3, r, 5);
    test::addServoPlatens(sim, r, 0.3);
    sim.setGravity(Vec3(0, 0, -9.81));
    sim.applyLoad(3, Vec3(1e-3, 0, 0), Vec3(0, 1e-9, 0));
    // A side pressure about the block's vertical axis (its carriers and magnitudes travel).
    LateralPressure lp;
    lp.axisPoint = Vec3(3.0 * r, 3.0 * r, 0.0);
    lp.radius = 4.0 * r;
    lp.pressure = 1e3;
    sim.enableLateralPressure(lp);
    // A few bonds weak enough to break under the load: the failure log and broken slots travel.
    for (std::size_t b = 0; b < 6; ++b) sim.bonds()->sigmaC[b] = 1e5;
    for (int k = 0; k < 300; ++k) sim.cycle();
    return sim;
}

Simulation roundTrip(const Simulation& sim) {
    std::stringstream buf;
    sim.saveState(buf);
    return Simulation::loadState(buf);
}

TEST(Serialization, RestoredCopyContinuesBitForBit) {
    Simulation original = loadedBlock();
    ASSERT_GT(original.failures().size(), 0u);
    Simulation copy = roundTrip(original);
    EXPECT_EQ(copy.stateHash(), original.stateHash());
    EXPECT_EQ(copy.time(), original.time());
    ASSERT_EQ(copy.failures().size(), original.failures().size());
    for (std::size_t k = 0; k < copy.failures().size(); ++k) {
        const BondFailure &a = copy.failures()[k], &b = original.failures()[k];
        EXPECT_EQ(a.bond, b.bond);
        EXPECT_EQ(a.particle1, b.particle1);
        EXPECT_EQ(a.particle2, b.particle2);
        EXPECT_EQ(a.time, b.time);
        EXPECT_EQ(a.cause, b.cause);
        EXPECT_EQ(a.sigma, b.sigma);
        EXPECT_EQ(a.tau, b.tau);
        EXPECT_EQ(a.radius, b.radius);
        EXPECT_EQ(a.initialRadius, b.initialRadius);
        EXPECT_EQ(a.position, b.position);
    }
    EXPECT_EQ(copy.cyclesDone(), original.cyclesDone());
    EXPECT_EQ(copy.effects(), original.effects());

    for (int k = 0; k < 500; ++k) {
        original.cycle();
        copy.cycle();
    }
    EXPECT_EQ(copy.stateHash(), original.stateHash());

    RelaxSettings rs;
    rs.ratio = 1e-4;
    rs.maxCycles = 100000;
    const RelaxResult a = original.relax(rs);
    const RelaxResult b = copy.relax(rs);
    EXPECT_TRUE(a.converged);
    EXPECT_EQ(a.cycles, b.cycles);
    EXPECT_EQ(a.ratio, b.ratio);
    EXPECT_EQ(copy.stateHash(), original.stateHash());
    EXPECT_EQ(copy.wallForce(1), original.wallForce(1));
    ASSERT_EQ(copy.failures().size(), original.failures().size());
    for (std::size_t k = 0; k < copy.failures().size(); ++k) {
        EXPECT_EQ(copy.failures()[k].bond, original.failures()[k].bond);
        EXPECT_EQ(copy.failures()[k].sigma, original.failures()[k].sigma);
    }
}

// The engine keeps interaction loads in incidence order and the file keeps them per interaction
// (docs/checkpoints.md): a copy read back writes the same bytes as the original, so the
// conversion loses nothing in either direction.
TEST(Serialization, ARestoredCopyWritesTheSameBytes) {
    const Simulation original = loadedBlock();
    std::stringstream first;
    original.saveState(first);
    std::stringstream again;
    roundTrip(original).saveState(again);
    EXPECT_EQ(again.str(), first.str());
}

TEST(Serialization, ARestoredCopyTakesAnotherThreadCountWithoutLeavingItsPath) {
    // A checkpoint holds the interrupted run's thread count; a resumed run sets its own
    // (scene::resumeScene) without a new setup, and continues bit for bit.
    Simulation original = loadedBlock();
    Simulation copy = roundTrip(original);
    copy.setThreads(2);
    EXPECT_EQ(copy.integrator().threads, 2);
    for (int k = 0; k < 200; ++k) {
        original.cycle();
        copy.cycle();
    }
    EXPECT_EQ(copy.stateHash(), original.stateHash());
    EXPECT_THROW(copy.setThreads(-1), ParameterError);
}

TEST(Serialization, SavesBeforeSetUpToo) {
    Simulation sim;
    test::buildBondedBlock(sim, 3, 3, 3, 1e-5, 2);
    test::addServoPlatens(sim, 1e-5, 0.1);
    Simulation copy = roundTrip(sim);
    for (int k = 0; k < 200; ++k) {
        sim.cycle();
        copy.cycle();
    }
    EXPECT_EQ(copy.stateHash(), sim.stateHash());
}

TEST(Serialization, RefusesForeignTruncatedAndNewerStreams) {
    std::stringstream foreign("not a checkpoint at all, just text");
    EXPECT_THROW(Simulation::loadState(foreign), ParameterError);

    std::stringstream buf;
    loadedBlock().saveState(buf);
    const std::string bytes = buf.str();
    std::stringstream truncated(bytes.substr(0, bytes.size() / 2));
    EXPECT_THROW(Simulation::loadState(truncated), ParameterError);

    std::string newer = bytes;
    newer[8] = 99;  // version field, least significant byte first
    std::stringstream newerStream(newer);
    try {
        Simulation::loadState(newerStream);
        FAIL() << "a newer version was accepted";
    } catch (const ParameterError& e) {
        EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace agedem::engine
