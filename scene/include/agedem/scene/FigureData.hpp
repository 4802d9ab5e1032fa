#pragma once
/// Data files for the paper's figures of a run's contact state (docs/outputs.md, "Figure
/// data"): the contact points on the servo platen (Fig. 11) and the force chains (Fig. 12).
/// Broken bonds and their causes are in failures.csv, written by the runner.
///
/// Both write atomically (writeAtomically) and throw std::runtime_error when they cannot write,
/// std::invalid_argument for a wall that does not exist; they never print.

#include <agedem/engine/Simulation.hpp>

#include <filesystem>

namespace agedem::scene {

/// One row per particle on wall `servoWall` with a normal force > 0 at the last force
/// evaluation: `x_m,y_m,normal_force_N` (contact point, m, and compressive normal force, N). The
/// scenes' platens are normal to z, so x and y are coordinates in the platen plane. The forces
/// sum to Simulation::wallForce(servoWall).
void writePlatenContactsCsv(const engine::Simulation& sim, std::size_t servoWall,
                            const std::filesystem::path& path);

/// One row per force-carrying link: every active bond with a non-zero normal force and every
/// touching particle-particle contact, `x1_m,y1_m,z1_m,x2_m,y2_m,z2_m,force_N` (the two particle
/// centres, m, and the magnitude of the normal force, N: a bond in tension or compression, a
/// contact in compression). Wall contacts are left out (they are writePlatenContactsCsv's).
void writeForceChainsCsv(const engine::Simulation& sim, const std::filesystem::path& path);

}  // namespace agedem::scene
