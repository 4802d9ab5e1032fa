#pragma once
// Small test assemblies shared by the engine tests.
#include <agedem/engine/Simulation.hpp>

namespace agedem::test {

/// A jittered simple-cubic block of nx x ny x nz bonded spheres of radius r (m) resting with its
/// lowest layer at z = r; bonds between neighbours within 5 % of r; contacts on.
inline void buildBondedBlock(engine::Simulation& sim, int nx, int ny, int nz, double r,
                             std::uint64_t seed, double jitter = 0.02) {
    engine::PortableRng rng(seed);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const engine::Vec3 x(2 * r * i, 2 * r * j, r + 2 * r * k);
                const engine::Vec3 dx(rng.uniform() - 0.5, rng.uniform() - 0.5,
                                      rng.uniform() - 0.5);
                sim.particles().add(x + jitter * r * dx, r * (1.0 + 0.01 * (rng.uniform() - 0.5)),
                                    2650);
            }
    engine::BondMaterial m;
    m.youngsModulus = 70e9;
    engine::StrengthDistribution sd;
    sd.tensileMean = sd.shearMean = 1e12;  // unbreakable unless a test says otherwise
    sd.seed = seed;
    sim.bondNeighbours(m, 0.1 * r, sd);
    engine::ContactMaterial cm;
    cm.youngsModulus = 70e9;
    sim.enableContacts(cm);
}

}  // namespace agedem::test
