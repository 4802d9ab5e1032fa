// The lateral boundary condition of the contact disk (docs/physics.md, "Lateral pressure") and
// per-wall friction: a bonded cylinder under a platen and a side pressure carries, inside, the
// stresses prescribed on its boundary, and each wall limits its contacts' shear by its own
// friction coefficient.
#include <agedem/engine/Packing.hpp>
#include <agedem/engine/Simulation.hpp>
#include <agedem/test/Blocks.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace {

using namespace agedem::engine;

constexpr double kRadius = 4e-6;   // m, disk radius
constexpr double kHeight = 3e-6;   // m
constexpr double kSigmaZ = 1e9;    // Pa, platen stress (paper Table 5 order)
constexpr double kSigmaT = 250e6;  // Pa, lateral pressure (paper Table 5 order)

struct Disk {
    Simulation sim;
    std::size_t lid = 0;
    double bottom = 0.0, top = 0.0;
};

Disk bondedDisk(double lateralPressure, double servoStress, bool contacts = true) {
    Disk d;
    PackingSpec ps;
    ps.domain = CylinderDomain{Vec3(0, 0, 0.5 * kHeight), kRadius, kHeight};
    ps.radius = RadiusField::uniform(0.36e-6, 0.25);
    ps.seed = 5;
    const PackingResult pack = generatePacking(ps);
    loadPacking(pack, d.sim.particles(), 2650.0);
    d.bottom = 1e300;
    d.top = -1e300;
    for (std::size_t p = 0; p < pack.positions.size(); ++p) {
        d.bottom = std::min(d.bottom, pack.positions[p].z() - pack.radii[p]);
        d.top = std::max(d.top, pack.positions[p].z() + pack.radii[p]);
    }
    BondMaterial bm;  // 70 GPa, kn/ks 2.5: the paper's Table 2
    StrengthDistribution sd;
    sd.tensileMean = sd.shearMean = 1e12;  // unbreakable: this is about the boundary stresses
    d.sim.bondNeighbours(bm, pack.stats.gapTolerance, sd);
    ContactMaterial cm;
    cm.friction = 0.5;
    if (contacts) d.sim.enableContacts(cm);
    // Frictionless base and platen: the lateral pressure alone sets the radial stress.
    ContactMaterial smooth = cm;
    smooth.friction = 0.0;
    Wall base;
    base.point = Vec3(0, 0, d.bottom);
    base.normal = Vec3::UnitZ();
    d.sim.addWall(base, smooth);
    Wall lid;
    lid.point = Vec3(0, 0, d.top);
    lid.normal = -Vec3::UnitZ();
    d.lid = d.sim.addWall(lid, smooth);
    ServoSettings servo;
    servo.wall = d.lid;
    servo.targetForce = servoStress * std::numbers::pi * kRadius * kRadius;
    servo.maxSpeed = 1e-4 * 0.36e-6;
    servo.tolerance = 1e-4;
    d.sim.enableServo(servo);
    if (lateralPressure != 0.0) {
        LateralPressure lp;
        lp.radius = kRadius;
        lp.pressure = lateralPressure;
        d.sim.enableLateralPressure(lp);
    }
    d.sim.setup();
    return d;
}

TEST(LateralPressure, LoadedAreaIsTheSideAndTheForcesSumToPressureTimesArea) {
    Disk d = bondedDisk(kSigmaT, kSigmaZ);
    const double height = d.top - d.bottom;
    // The cells tile the side between the lowest and the highest particle surface.
    EXPECT_NEAR(d.sim.lateralArea(), 2.0 * std::numbers::pi * kRadius * height,
                1e-12 * d.sim.lateralArea());
    EXPECT_NEAR(d.sim.lateralForce(), kSigmaT * d.sim.lateralArea(), 1e-9 * d.sim.lateralForce());
    const auto effects = d.sim.effects();
    EXPECT_NE(std::find(effects.begin(), effects.end(), "lateral"), effects.end());
    // The pressure is radial and inward: its forces sum to zero and point at the axis.
    Simulation bare = bondedDisk(0.0, kSigmaZ).sim;
    bare.computeForces();
    d.sim.computeForces();
    Vec3 net = Vec3::Zero();
    double inward = 0.0;
    for (std::size_t p = 0; p < d.sim.particles().size(); ++p) {
        const Vec3 f = d.sim.particles().force()[p] - bare.particles().force()[p];
        net += f;
        const Vec3 x = d.sim.particles().position()[p];
        inward -= f.x() * x.x() + f.y() * x.y();
        EXPECT_NEAR(f.z(), 0.0, 1e-12 * d.sim.lateralForce());
    }
    EXPECT_LT(net.norm(), 1e-9 * d.sim.lateralForce());
    EXPECT_GT(inward, 0.0);
    // No moment about the axis either (a frictionless disk must not spin).
    double moment = 0.0;
    for (const auto& [p, f] : d.sim.lateralLoads()) {
        const Vec3& x = d.sim.particles().position()[p];
        moment += x.x() * f.y() - x.y() * f.x();
    }
    EXPECT_LT(std::abs(moment), 1e-9 * d.sim.lateralForce() * kRadius);
}

/// Breaks every bond of the carrier farthest from the axis of a relaxed disk, relaxes again and
/// checks that the side's load went on to bonded particles and the equilibrium survived.
void expectCutCarrierHandsItsPatchOn(Disk d) {
    RelaxSettings rs;
    rs.ratio = 1e-4;
    rs.kind = RatioKind::Max;
    rs.maxCycles = 20000;
    ASSERT_TRUE(d.sim.relax(rs).converged);
    double total = 0.0;
    for (const auto& load : d.sim.lateralLoads()) total += load.second.norm();
    const auto& pos = d.sim.particles().position();
    ParticleIndex cut = d.sim.lateralLoads().front().first;
    for (const auto& load : d.sim.lateralLoads())
        if (std::hypot(pos[load.first].x(), pos[load.first].y()) >
            std::hypot(pos[cut].x(), pos[cut].y()))
            cut = load.first;
    const Vec3 before = pos[cut];
    const BondStore& bs = *d.sim.bonds();
    std::size_t cutBonds = 0;
    for (std::size_t b = 0; b < bs.size(); ++b) {
        const auto bi = static_cast<BondIndex>(b);
        if (bs.isActive(bi) && (bs.i[b] == cut || bs.j[b] == cut)) {
            d.sim.breakBond(bi, FailureCause::StressCorrosion);
            ++cutBonds;
        }
    }
    ASSERT_GT(cutBonds, 0u);
    const RelaxResult r = d.sim.relax(rs);
    EXPECT_TRUE(r.converged) << "ratio " << r.ratio << " after " << r.cycles << " cycles";
    double after = 0.0;
    for (const auto& [p, f] : d.sim.lateralLoads()) {
        EXPECT_NE(p, cut) << "the cut particle still carries the side";
        after += f.norm();
    }
    EXPECT_NEAR(after, total, 1e-3 * total) << "the side's load is kept";
    // The cut particle is not driven away: within a few of its radii of where it was.
    EXPECT_LT((d.sim.particles().position()[cut] - before).norm(),
              5.0 * d.sim.particles().radius()[cut]);
}

TEST(LateralPressure, ACarrierThatLosesItsLastBondHandsItsPatchOn) {
    // A carrier cut out of the bond network by failures (an asperity tip that corrodes away)
    // cannot pass the side's load into the disk. Pushed on alone it is driven into its
    // neighbours (with contacts) or through the disk and out of it (without: no relaxation
    // converges). Its patch goes to the nearest bonded particle, so the side's total load and the
    // equilibrium survive.
    expectCutCarrierHandsItsPatchOn(bondedDisk(kSigmaT, kSigmaZ));
    expectCutCarrierHandsItsPatchOn(bondedDisk(kSigmaT, kSigmaZ, false));
}

TEST(LateralPressure, MeanStressInsideTheDiskIsThePrescribedOne) {
    Disk d = bondedDisk(kSigmaT, kSigmaZ);
    RelaxSettings rs;
    rs.ratio = 1e-5;
    rs.kind = RatioKind::Max;
    rs.maxCycles = 60000;
    const RelaxResult r = d.sim.relax(rs);
    ASSERT_TRUE(r.converged) << r.message;
    const double height = d.sim.wall(d.lid).point.z() - d.bottom;
    const double volume = std::numbers::pi * kRadius * kRadius * height;
    const Eigen::Matrix3d s = d.sim.interactionStress(volume);
    // Compression-positive, as the paper states sigma_rr and sigma_tt.
    const double lateral = -0.5 * (s(0, 0) + s(1, 1));
    const double axial = -s(2, 2);
    // The tractions act on the particles' centres, about one radius inside the nominal
    // boundary, so the stress they carry through a volume V = pi R^2 H is the prescribed one
    // times a lever ratio: the carriers' radius over R laterally, the centre-to-centre height of
    // the platen contacts over H axially (docs/physics.md, "Lateral pressure"). Both sides of
    // that balance are measured here: inside from the bonds and contacts, outside from the
    // loads and their points of application.
    const auto& pos = d.sim.particles().position();
    double leverSum = 0.0, forceSum = 0.0;
    for (const auto& [p, f] : d.sim.lateralLoads()) {
        leverSum += std::hypot(pos[p].x(), pos[p].y()) * f.norm();
        forceSum += f.norm();
    }
    // The self-equilibrating correction changes the carriers' forces by a small fraction only.
    EXPECT_NEAR(forceSum, d.sim.lateralForce(), 1e-2 * forceSum);
    double zLid = 0.0, fLid = 0.0, zBase = 0.0, fBase = 0.0;
    for (const ContactRecord& c : d.sim.contactRecords()) {
        if (c.wall == static_cast<int>(d.lid)) {
            zLid += pos[c.i].z() * c.normalForce;
            fLid += c.normalForce;
        } else if (c.wall == 0) {
            zBase += pos[c.i].z() * c.normalForce;
            fBase += c.normalForce;
        }
    }
    // Moment of the side loads over V: sum rho |F| / (2 V) (trace of the in-plane part / 2).
    const double lateralExpected = leverSum / (2.0 * volume);
    const double axialExpected =
        (fLid / (std::numbers::pi * kRadius * kRadius)) * (zLid / fLid - zBase / fBase) / height;
    std::printf(
        "prescribed lateral %.4g Pa, axial %.4g Pa; inside: lateral %.4g (lever-corrected "
        "%.4g), axial %.4g (%.4g)\n",
        kSigmaT, kSigmaZ, lateral, lateralExpected, axial, axialExpected);
    // The servo holds the platen stress; the side carries the prescribed pressure.
    EXPECT_NEAR(fLid, kSigmaZ * std::numbers::pi * kRadius * kRadius, 2e-4 * fLid);
    // Equilibrium transmits both into the disk, to within the relaxation residual and the
    // few carriers whose centres are not at the mean lever.
    EXPECT_NEAR(lateral, lateralExpected, 0.01 * lateralExpected);
    EXPECT_NEAR(axial, axialExpected, 0.01 * axialExpected);
    EXPECT_GT(lateral, 0.85 * kSigmaT);
    // The two are independent: without the side pressure the lateral stress is small.
    Disk free = bondedDisk(0.0, kSigmaZ);
    ASSERT_TRUE(free.sim.relax(rs).converged);
    const Eigen::Matrix3d s0 = free.sim.interactionStress(volume);
    EXPECT_LT(std::abs(0.5 * (s0(0, 0) + s0(1, 1))), 0.1 * kSigmaT);
}

TEST(LateralPressure, RejectsImpossibleSettings) {
    Simulation sim;
    LateralPressure lp;
    lp.radius = 0.0;
    EXPECT_THROW(sim.enableLateralPressure(lp), ParameterError);
    lp.radius = 1e-6;
    lp.pressure = std::nan("");
    EXPECT_THROW(sim.enableLateralPressure(lp), ParameterError);
}

// A bonded block pressed between a base and a lid with a tangential load on it: each wall's
// contact shear is bounded by that wall's own friction coefficient (the half-grain's symmetry
// plane is frictionless while the platen is not).
TEST(WallFriction, EachWallLimitsShearByItsOwnCoefficient) {
    for (const double baseFriction : {0.0, 0.3}) {
        Simulation sim;
        const double r = 1e-5;
        agedem::test::buildBondedBlock(sim, 3, 3, 2, r, 7);
        agedem::test::addServoPlatens(sim, r, 1.0, 0.5, baseFriction);
        // 0.3 N tangential against 1 N normal: the lid (mu 0.5) can hold it alone.
        const std::size_t n = sim.particles().size();
        for (std::size_t p = 0; p < n; ++p)
            sim.applyLoad(static_cast<ParticleIndex>(p), Vec3(0.3 / static_cast<double>(n), 0, 0));
        RelaxSettings rs;
        rs.ratio = 1e-6;
        rs.kind = RatioKind::Max;
        rs.maxCycles = 400000;
        const RelaxResult res = sim.relax(rs);
        SCOPED_TRACE("base friction " + std::to_string(baseFriction));
        ASSERT_TRUE(res.converged) << res.message;
        Vec3 baseShear = Vec3::Zero(), lidShear = Vec3::Zero();
        double baseNormal = 0.0, lidNormal = 0.0, baseWorst = 0.0;
        for (const ContactRecord& c : sim.contactRecords()) {
            if (c.wall == 0) {
                baseShear += c.shearForce;
                baseNormal += c.normalForce;
                baseWorst = std::max(baseWorst, c.shearForce.norm() / c.normalForce);
            } else if (c.wall == 1) {
                lidShear += c.shearForce;
                lidNormal += c.normalForce;
                EXPECT_LE(c.shearForce.norm(), 0.5 * c.normalForce * (1.0 + 1e-9));
            }
        }
        EXPECT_LE(baseWorst, baseFriction * (1.0 + 1e-9));
        // The walls hold the tangential load between them.
        EXPECT_NEAR(std::abs((baseShear + lidShear).x()), 0.3, 1e-3);
        if (baseFriction == 0.0) {
            EXPECT_EQ(baseShear.norm(), 0.0);
            EXPECT_NEAR(std::abs(lidShear.x()), 0.3, 1e-3);
        }
        EXPECT_GT(baseNormal, 0.0);
        EXPECT_GT(lidNormal, 0.0);
    }
}

}  // namespace
