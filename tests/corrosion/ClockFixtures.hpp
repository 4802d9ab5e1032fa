#pragma once
// A small bonded block under a servo platen for the clock tests (pattern of
// tests/engine/SystemTest.cpp servoBlock), with strengths drawn for stress-corrosion runs.
#include <agedem/engine/Simulation.hpp>

#include <algorithm>
#include <cstdint>

namespace agedem::test {

/// n x n x n bonded block of spheres of radius r = 10 um between a fixed bottom wall (0) and a
/// servo lid (1) pushing with `target` N. Tensile strengths ~ U-like spread around
/// `sigmaCMean` Pa (normal, sd = 10 %), shear strengths 10x (shear never governs here).
inline engine::Simulation clockBlock(int n, double target, double sigmaCMean,
                                     std::uint64_t seed = 11) {
    using namespace engine;
    Simulation sim;
    const double r = 1e-5;
    // Not buildBondedBlock: its touching, slightly overlapping spheres leave contact prestress
    // that dominates the bond stresses (the block dilates as bonds corrode). Here neighbours
    // start 2 % of r apart, so the bonds carry the platen load only.
    {
        PortableRng g(seed);
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const Vec3 x(2.02 * r * i, 2.02 * r * j, 1.02 * r + 2.02 * r * k);
                    const Vec3 dx(g.uniform() - 0.5, g.uniform() - 0.5, g.uniform() - 0.5);
                    sim.particles().add(x + 0.02 * r * dx, r, 2650);
                }
        BondMaterial m;
        m.youngsModulus = 70e9;
        StrengthDistribution sd;
        sd.tensileMean = sd.shearMean = 1e12;
        sd.seed = seed;
        sim.bondNeighbours(m, 0.1 * r, sd);
        ContactMaterial cm;
        cm.youngsModulus = 70e9;
        sim.enableContacts(cm);
    }
    PortableRng rng(seed + 1000);
    BondStore& bs = *sim.bonds();
    for (std::size_t b = 0; b < bs.size(); ++b) {
        bs.sigmaC[b] = sigmaCMean * (0.8 + 0.4 * rng.uniform());
        bs.tauC[b] = 10.0 * sigmaCMean;
    }
    ContactMaterial wm;
    wm.youngsModulus = 70e9;
    Wall bottom;
    bottom.point = Vec3(0, 0, 0);
    bottom.normal = Vec3::UnitZ();
    sim.addWall(bottom, wm);
    double top = 0.0;
    for (const auto& x : sim.particles().position()) top = std::max(top, x.z());
    Wall lid;
    lid.point = Vec3(0, 0, top + 1.02 * r);
    lid.normal = -Vec3::UnitZ();
    sim.addWall(lid, wm);
    ServoSettings s;
    s.wall = 1;
    s.targetForce = target;
    s.maxSpeed = 1e-3 * r;
    s.tolerance = 1e-4;
    sim.enableServo(s);
    return sim;
}

}  // namespace agedem::test
