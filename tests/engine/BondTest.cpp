// Two bonded spheres under prescribed axial, shear, bending and twist increments, against the
// closed forms of the parallel bond (Potyondy & Cundall 2004; docs/physics.md "bond law").
#include <agedem/engine/Simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace agedem::engine;

namespace {

constexpr double kR = 10e-6;  // particle radius, m
constexpr double kE = 70e9;   // bond modulus, Pa
constexpr double kRatio = 2.5;

struct Pair {
    Simulation sim;
    BondIndex bond = 0;
    double knBar = kE / (2 * kR), ksBar = kE / (2 * kR) / kRatio;
    pbond::Section sec = pbond::section(kR);
};

// Both particles are kinematic (fixed), so the prescribed motion is exact.
std::unique_ptr<Pair> makePair(double sigmaC = 1e12, double tauC = 1e12) {
    auto p = std::make_unique<Pair>();
    auto& ps = p->sim.particles();
    ps.add(Vec3(0, 0, 0), kR, 2650);
    ps.add(Vec3(2 * kR, 0, 0), kR, 2650);
    ps.fixed()[0] = ps.fixed()[1] = 1;
    BondMaterial m;
    m.youngsModulus = kE;
    m.stiffnessRatio = kRatio;
    p->bond = p->sim.addBond(0, 1, m, sigmaC, tauC);
    IntegratorSettings is;
    is.dt = 1.0;
    is.localDamping = 0.0;
    p->sim.setIntegrator(is);
    return p;
}

// Moves particle 1 by `disp` and rotates it by `rot` over one cycle (dt = 1).
void impose(Pair& p, const Vec3& disp, const Vec3& rot) {
    p.sim.particles().velocity()[1] = disp;
    p.sim.particles().angularVelocity()[1] = rot;
    p.sim.cycle();
    p.sim.particles().velocity()[1].setZero();
    p.sim.particles().angularVelocity()[1].setZero();
}

}  // namespace

TEST(ParallelBond, AxialForceStressAndEnergy) {
    auto p = makePair();
    const double d = 1e-9;  // opening, m
    impose(*p, Vec3(d, 0, 0), Vec3::Zero());
    const Vec3 f1 = p->sim.particles().force()[1];
    const double fn = p->knBar * p->sec.area * d;  // kn_bar A du (tension)
    EXPECT_NEAR(f1.x(), -fn, 1e-9 * fn);
    EXPECT_NEAR(f1.y(), 0.0, 1e-12 * fn);
    EXPECT_NEAR(p->sim.particles().force()[0].x(), fn, 1e-9 * fn);  // reaction
    const auto st = p->sim.bondStress(p->bond);
    EXPECT_NEAR(st.sigma, fn / p->sec.area, 1e-9 * st.sigma);
    EXPECT_NEAR(st.tau, 0.0, 1e-6);
    const double energy =
        pbond::strainEnergy(p->sim.bondDeformation(p->bond), kR, p->knBar, p->ksBar);
    EXPECT_NEAR(energy, 0.5 * fn * d, 1e-9 * energy);  // work of a linear spring
}

TEST(ParallelBond, CompressionIsNegativeStress) {
    auto p = makePair();
    impose(*p, Vec3(-1e-9, 0, 0), Vec3::Zero());
    EXPECT_LT(p->sim.bondStress(p->bond).sigma, 0.0);
    EXPECT_GT(p->sim.particles().force()[1].x(), 0.0);  // pushed back out
}

TEST(ParallelBond, ShearForceAndTorqueArm) {
    auto p = makePair();
    const double d = 1e-10;
    impose(*p, Vec3(0, d, 0), Vec3::Zero());
    const Vec3 f1 = p->sim.particles().force()[1];
    const double fs = p->ksBar * p->sec.area * d;
    EXPECT_NEAR(f1.y(), -fs, 1e-6 * fs);
    // Shear force at the contact point (mid-way) gives each particle a torque F R about z.
    const Vec3 t1 = p->sim.particles().torque()[1];
    EXPECT_NEAR(t1.z(), fs * kR, 1e-5 * fs * kR);
    const auto st = p->sim.bondStress(p->bond);
    EXPECT_NEAR(st.tau, fs / p->sec.area, 1e-6 * st.tau);
}

TEST(ParallelBond, BendingMomentAndRimStress) {
    auto p = makePair();
    const double th = 1e-6;  // rad about y
    impose(*p, Vec3::Zero(), Vec3(0, th, 0));
    const double mb = p->knBar * p->sec.inertia * th;  // kn_bar I dtheta
    const Vec3 t1 = p->sim.particles().torque()[1];
    // Rotating particle 1 also moves its contact point: the shear that produces is removed by
    // translating the particle back; here we only check the bending part about y.
    EXPECT_NEAR(t1.y(), -mb - p->ksBar * p->sec.area * (th * kR) * kR, 1e-6 * mb);
    const auto def = p->sim.bondDeformation(p->bond);
    EXPECT_NEAR(def.bend, th, 1e-12);
    const auto st = p->sim.bondStress(p->bond);
    EXPECT_NEAR(st.sigma, mb * kR / p->sec.inertia, 1e-6 * st.sigma);  // |Mb| R / I
}

TEST(ParallelBond, TwistMoment) {
    auto p = makePair();
    const double th = 1e-5;
    impose(*p, Vec3::Zero(), Vec3(th, 0, 0));
    const double mt = p->ksBar * p->sec.polar * th;  // ks_bar J dtheta
    EXPECT_NEAR(p->sim.particles().torque()[1].x(), -mt, 1e-9 * mt);
    EXPECT_NEAR(p->sim.particles().torque()[0].x(), mt, 1e-9 * mt);
    const auto st = p->sim.bondStress(p->bond);
    EXPECT_NEAR(st.tau, mt * kR / p->sec.polar, 1e-9 * st.tau);
}

TEST(ParallelBond, BreaksExactlyAtTensileStrength) {
    const double d = 1e-9;
    const double sigma = (kE / (2 * kR)) * d;
    {
        auto p = makePair(sigma * (1 + 1e-9));
        impose(*p, Vec3(d, 0, 0), Vec3::Zero());
        EXPECT_TRUE(p->sim.bonds()->isActive(p->bond));
        EXPECT_TRUE(p->sim.failures().empty());
    }
    {
        auto p = makePair(sigma * (1 - 1e-9));
        impose(*p, Vec3(d, 0, 0), Vec3::Zero());
        EXPECT_FALSE(p->sim.bonds()->isActive(p->bond));
        ASSERT_EQ(p->sim.failures().size(), 1u);
        EXPECT_EQ(p->sim.failures()[0].cause, FailureCause::Tension);
        EXPECT_NEAR(p->sim.failures()[0].sigma, sigma, 1e-6 * sigma);
        EXPECT_DOUBLE_EQ(p->sim.particles().force()[1].norm(), 0.0);  // load vanishes
    }
}

TEST(ParallelBond, BreaksExactlyAtShearStrength) {
    const double th = 1e-5;
    const double tau = (kE / (2 * kR) / kRatio) * th * kR;  // twist only: ks theta R
    {
        auto p = makePair(1e12, tau * (1 + 1e-9));
        impose(*p, Vec3::Zero(), Vec3(th, 0, 0));
        EXPECT_TRUE(p->sim.bonds()->isActive(p->bond));
    }
    {
        auto p = makePair(1e12, tau * (1 - 1e-9));
        impose(*p, Vec3::Zero(), Vec3(th, 0, 0));
        ASSERT_EQ(p->sim.failures().size(), 1u);
        EXPECT_EQ(p->sim.failures()[0].cause, FailureCause::Shear);
    }
}

TEST(ParallelBond, ShrinkingRadiusKeepsAxialStressAndScalesForce) {
    // Total formulation: Fn = kn_bar A(Rb) un, so halving Rb quarters Fn and keeps Fn / A.
    auto p = makePair();
    impose(*p, Vec3(1e-9, 0, 0), Vec3::Zero());
    const double f0 = p->sim.particles().force()[1].norm();
    const double s0 = p->sim.bondStress(p->bond).sigma;
    p->sim.setBondRadius(p->bond, 0.5 * kR);
    p->sim.computeForces();
    EXPECT_NEAR(p->sim.particles().force()[1].norm(), 0.25 * f0, 1e-9 * f0);
    EXPECT_NEAR(p->sim.bondStress(p->bond).sigma, s0, 1e-9 * s0);
}

// bondLoads reports the loads the force loop applied (outputs draw force chains from it): an
// opening plus a shear gives Fn and |Fs| equal to the forces the particle feels; a broken bond
// carries nothing.
TEST(ParallelBond, LoadsAreTheAppliedForcesAndVanishWhenBroken) {
    auto p = makePair();
    const double dn = 1e-9, ds = 1e-10;  // opening and shear displacement, m
    impose(*p, Vec3(dn, ds, 0), Vec3::Zero());
    const Vec3 f1 = p->sim.particles().force()[1];
    // Split the force on particle 1 along the (slightly rotated) bond axis and across it.
    const auto& x = p->sim.particles().position();
    const Vec3 n = (x[1] - x[0]).normalized();
    const pbond::Loads l = p->sim.bondLoads(p->bond);
    EXPECT_NEAR(l.fn, -f1.dot(n), 1e-9 * l.fn);
    EXPECT_NEAR(l.fn, p->knBar * p->sec.area * dn, 1e-6 * l.fn);
    EXPECT_NEAR(l.fs, (f1 - f1.dot(n) * n).norm(), 1e-6 * l.fs);
    // The closed form to the first order: the opening, seen in the rotated bond plane, takes
    // dn ds / (2 R) off the shear displacement (a relative 5e-5 here).
    EXPECT_NEAR(l.fs, p->ksBar * p->sec.area * ds, 1e-4 * l.fs);
    const pbond::Stress s = pbond::stressFromLoads(l.fn, l.fs, l.mt, l.mb, kR);
    const pbond::Stress st = p->sim.bondStress(p->bond);
    EXPECT_NEAR(s.sigma, st.sigma, 1e-9 * st.sigma);
    EXPECT_NEAR(s.tau, st.tau, 1e-9 * st.tau);
    p->sim.breakBond(p->bond, FailureCause::Tension);
    const pbond::Loads z = p->sim.bondLoads(p->bond);
    EXPECT_EQ(z.fn, 0.0);
    EXPECT_EQ(z.fs, 0.0);
    EXPECT_EQ(z.mt, 0.0);
    EXPECT_EQ(z.mb, 0.0);
}
