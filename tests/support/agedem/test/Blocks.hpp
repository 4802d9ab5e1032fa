#pragma once
// Small test assemblies shared by the engine and corrosion tests.
#include <agedem/engine/Simulation.hpp>

#include <algorithm>

namespace agedem::test {

/// Geometry of a test block, in multiples of the sphere radius r.
struct BlockOptions {
    double jitter = 0.02;        ///< random offset of each centre, +- jitter r / 2 per axis
    double spacing = 2.0;        ///< lattice spacing (2 = touching spheres)
    double baseHeight = 1.0;     ///< height of the lowest layer's centres
    double radiusSpread = 0.01;  ///< relative radius spread (0 = all exactly r)
    bool contacts = true;        ///< enable particle contacts
};

/// A jittered simple-cubic block of nx x ny x nz bonded spheres of radius r (m) resting with its
/// lowest layer at z = baseHeight r; bonds between neighbours within 5 % of r.
inline void buildBondedBlock(engine::Simulation& sim, int nx, int ny, int nz, double r,
                             std::uint64_t seed, const BlockOptions& o = {}) {
    engine::PortableRng rng(seed);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const engine::Vec3 x(o.spacing * r * i, o.spacing * r * j,
                                     o.baseHeight * r + o.spacing * r * k);
                const engine::Vec3 dx(rng.uniform() - 0.5, rng.uniform() - 0.5,
                                      rng.uniform() - 0.5);
                const double radius =
                    o.radiusSpread > 0.0 ? r * (1.0 + o.radiusSpread * (rng.uniform() - 0.5)) : r;
                sim.particles().add(x + o.jitter * r * dx, radius, 2650);
            }
    engine::BondMaterial m;
    m.youngsModulus = 70e9;
    engine::StrengthDistribution sd;
    sd.tensileMean = sd.shearMean = 1e12;  // unbreakable unless a test says otherwise
    sd.seed = seed;
    sim.bondNeighbours(m, 0.1 * r, sd);
    if (!o.contacts) return;
    engine::ContactMaterial cm;
    cm.youngsModulus = 70e9;
    sim.enableContacts(cm);
}

/// Adds a fixed base wall at z = 0 and a servo lid just above the highest particle (wall 1),
/// holding `target` N (compressive) within 1e-4; speed cap 1e-3 r per step. Wall friction
/// `friction` (the base gets `baseFriction` when that is >= 0).
inline void addServoPlatens(engine::Simulation& sim, double r, double target, double friction = 0.5,
                            double baseFriction = -1.0) {
    using engine::Vec3;
    engine::ContactMaterial wm;
    wm.youngsModulus = 70e9;
    wm.friction = friction;
    engine::Wall bottom;
    bottom.point = Vec3(0, 0, 0);
    bottom.normal = Vec3::UnitZ();
    engine::ContactMaterial bm = wm;
    if (baseFriction >= 0.0) bm.friction = baseFriction;
    sim.addWall(bottom, bm);
    double top = 0.0;
    for (const auto& x : sim.particles().position()) top = std::max(top, x.z());
    engine::Wall lid;
    lid.point = Vec3(0, 0, top + 1.02 * r);
    lid.normal = -Vec3::UnitZ();
    sim.addWall(lid, wm);
    engine::ServoSettings s;
    s.wall = 1;
    s.targetForce = target;
    s.maxSpeed = 1e-3 * r;
    s.tolerance = 1e-4;
    sim.enableServo(s);
}

}  // namespace agedem::test
