// Linear frictional contact: energy conservation of an undamped impact, the Coulomb limit.
#include <agedem/engine/Simulation.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

using namespace agedem::engine;

TEST(LinearContact, UndampedImpactConservesEnergyAndExchangesVelocity) {
    Simulation sim;
    const double r = 1e-3, rho = 2650, v0 = 1e-2;
    sim.particles().add(Vec3(0, 0, 0), r, rho);
    sim.particles().add(Vec3(2.1 * r, 0, 0), r, rho);
    sim.particles().velocity()[0] = Vec3(v0, 0, 0);
    ContactMaterial cm;
    cm.youngsModulus = 1e8;
    sim.enableContacts(cm);
    IntegratorSettings is;
    is.densityScaling = false;
    is.localDamping = 0.0;
    const double m = sim.particles().mass()[0];
    const double kn = cm.youngsModulus * std::numbers::pi * r * r / (2 * r);
    is.dt = 0.005 * std::sqrt(m / kn);
    sim.setIntegrator(is);
    const double e0 = 0.5 * m * v0 * v0;
    double maxOverlap = 0.0;
    // Flight time to contact plus the contact duration pi sqrt(m/(2k)), and some more.
    const double tEnd = 0.1 * r / v0 + 3 * std::numbers::pi * std::sqrt(m / (2 * kn));
    for (double t = 0; t < tEnd; t += is.dt) {
        sim.cycle();
        const auto& p = sim.particles().position();
        maxOverlap = std::max(maxOverlap, 2 * r - (p[1] - p[0]).norm());
    }
    const auto& v = sim.particles().velocity();
    const double e1 = 0.5 * m * (v[0].squaredNorm() + v[1].squaredNorm());
    ASSERT_GT(maxOverlap, 0.0);  // they did collide
    EXPECT_NEAR(e1, e0, 1e-4 * e0);
    EXPECT_NEAR(v[1].x(), v0, 1e-3 * v0);  // equal masses exchange velocities
    EXPECT_NEAR(v[0].x(), 0.0, 1e-3 * v0);
    // Peak overlap from energy: v0 sqrt(mu/k) with reduced mass m/2.
    EXPECT_NEAR(maxOverlap, v0 * std::sqrt(0.5 * m / kn), 2e-2 * maxOverlap);
}

namespace {
// A sphere on a wall, pressed by N and pulled sideways by T at the contact height so that no
// torque acts about the contact (pure sliding tendency).
double shearForceAfterLoading(double mu, double N, double T) {
    Simulation sim;
    const double r = 1e-3;
    sim.particles().add(Vec3(0, 0, r - 1e-7), r, 2650);
    ContactMaterial cm;
    cm.youngsModulus = 1e8;
    cm.friction = mu;
    sim.addWall(Wall{}, cm);
    // Force T at the centre plus the torque that moves its line of action to the contact point.
    sim.applyLoad(0, Vec3(T, 0, -N), Vec3(0, -T * r, 0));
    for (int c = 0; c < 3000; ++c) sim.cycle();
    const auto recs = sim.contactRecords();
    if (recs.empty()) return -1.0;
    return recs[0].shearForce.norm() / recs[0].normalForce;
}
}  // namespace

TEST(LinearContact, CoulombLimitWhenSliding) {
    const double mu = 0.5;
    EXPECT_NEAR(shearForceAfterLoading(mu, 1.0, 2.0), mu, 1e-9);  // T > mu N: slides at mu
}

TEST(LinearContact, SticksBelowCoulombLimit) {
    // Static: the contact carries exactly the applied T (ratio T / N), below mu.
    EXPECT_NEAR(shearForceAfterLoading(0.5, 1.0, 0.2), 0.2, 1e-3);
}

// A sphere that starts many Verlet skins away from a wall must still find it: the wall's
// candidate list is rebuilt as the sphere approaches, and the elastic impact conserves energy
// (rebound at the impact speed) with the analytic peak overlap v0 sqrt(m / kn), kn = E pi r.
TEST(LinearContact, SphereFromBeyondTheSkinBouncesElasticallyOffAWall) {
    Simulation sim;
    const double r = 1e-3, rho = 2650, v0 = 10.0;
    sim.particles().add(Vec3(0, 0, 2 * r), r, rho);  // a gap of five skins (skin 0.2 r)
    sim.particles().velocity()[0] = Vec3(0, 0, -v0);
    ContactMaterial cm;
    cm.youngsModulus = 1e8;
    sim.addWall(Wall{}, cm);
    IntegratorSettings is;
    is.densityScaling = false;
    is.localDamping = 0.0;
    const double m = sim.particles().mass()[0];
    const double kn = cm.youngsModulus * std::numbers::pi * r;
    is.dt = 0.005 * std::sqrt(m / kn);
    sim.setIntegrator(is);
    double maxOverlap = 0.0;
    // Flight to the wall and back past its start, plus the contact time pi sqrt(m / kn).
    const double tEnd = 2 * 1.2 * r / v0 + 2 * std::numbers::pi * std::sqrt(m / kn);
    for (double t = 0; t < tEnd; t += is.dt) {
        sim.cycle();
        maxOverlap = std::max(maxOverlap, r - sim.particles().position()[0].z());
    }
    ASSERT_GT(maxOverlap, 0.0);  // it reached the wall instead of passing through
    EXPECT_GT(sim.particles().position()[0].z(), 2 * r);  // and left it again
    EXPECT_NEAR(sim.particles().velocity()[0].z(), v0, 1e-3 * v0);
    EXPECT_NEAR(maxOverlap, v0 * std::sqrt(m / kn), 2e-2 * maxOverlap);
}

// A wall moved into a particle by hand, outside a cycle, is seen by the next force evaluation
// (only a cycle that found the lists valid uses the wall's candidate list).
TEST(LinearContact, AWallMovedByHandIsSeenByTheNextForceEvaluation) {
    Simulation sim;
    const double r = 1e-3;
    sim.particles().add(Vec3(0, 0, 10 * r), r, 2650);
    ContactMaterial cm;
    cm.youngsModulus = 1e8;
    sim.addWall(Wall{}, cm);
    sim.computeForces();
    EXPECT_EQ(sim.wallForce(0), 0.0);
    sim.wall(0).point = Vec3(0, 0, 9 * r + 1e-6);  // an overlap of 1 um
    sim.computeForces();
    const double expected = cm.youngsModulus * std::numbers::pi * r * 1e-6;
    EXPECT_NEAR(sim.wallForce(0), expected, 1e-9 * expected);
    EXPECT_NEAR(sim.particles().force()[0].z(), expected, 1e-9 * expected);
}

// A pair that touched with a shear history and then came apart (within the skin, so it stays a
// candidate pair) adds exactly nothing to its particles: the force sums add every candidate
// pair's slots without testing whether it touches, so the slots of a pair apart must hold +0.0.
TEST(LinearContact, APairThatCameApartAddsExactlyNothing) {
    Simulation sim;
    const double r = 1e-3;
    sim.particles().add(Vec3(0, 0, 0), r, 2650);
    sim.particles().add(Vec3(2 * r - 1e-6, 0, 0), r, 2650);     // overlaps 0 by 1 um
    sim.particles().add(Vec3(4.05 * r - 1e-6, 0, 0), r, 2650);  // apart from 1, within the skin
    sim.particles().velocity()[1] = Vec3(0, 1e-3, 0);           // slides on 0: a shear history
    ContactMaterial cm;
    cm.youngsModulus = 1e8;
    cm.friction = 0.5;
    sim.enableContacts(cm);
    IntegratorSettings is;  // real time, a step far below the contact period: still touching
    is.densityScaling = false;
    is.localDamping = 0.0;
    is.dt = 1e-7;  // s
    sim.setIntegrator(is);
    for (int c = 0; c < 3; ++c) sim.cycle();
    sim.computeForces();
    ASSERT_NE(sim.particles().force()[0].x(), 0.0);  // touching: normal force
    ASSERT_NE(sim.particles().force()[0].y(), 0.0);  // and the shear
    ASSERT_EQ(sim.contactRecords().size(), 1u);

    // Apart by about 0.02 r, less than half the skin: it stays a candidate pair.
    sim.particles().position()[0].x() -= 0.02 * r;
    sim.computeForces();
    EXPECT_TRUE(sim.contactRecords().empty());
    const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    for (std::size_t p = 0; p < 3; ++p) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(bits(sim.particles().force()[p][c]), 0u)
                << "particle " << p << " force " << c;
            EXPECT_EQ(bits(sim.particles().torque()[p][c]), 0u)
                << "particle " << p << " torque " << c;
        }
    }
}
