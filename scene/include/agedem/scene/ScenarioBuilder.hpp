#pragma once
/// ScenarioSpec -> engine::Simulation with only the effects the scene asks for:
/// packing, optional rough-surface carving (surface module), bonding, particle contacts (only
/// with [contacts]), a fixed bottom wall and a servo platen on top.

#include <agedem/engine/Simulation.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

namespace agedem::scene {

struct BuildReport {
    std::size_t packedParticles = 0;  ///< before carving
    std::size_t particles = 0;        ///< after carving
    std::size_t bonds = 0;
    double meanRadius = 0.0;  ///< m
    double porosity = 0.0;    ///< of the packing before carving
    double packingSeconds = 0.0;
    double carvedRms = 0.0;    ///< RMS of the carved top envelope, m (0 without surface)
    double surfaceRms = 0.0;   ///< RMS of the target surface at the same samples, m
    double topZ = 0.0;         ///< initial platen position, m
    double contactArea = 0.0;  ///< nominal area under the platen, m^2
    double lateralArea = 0.0;  ///< side area carrying the lateral pressure, m^2 (0 = none)
};

struct BuiltScene {
    engine::Simulation sim;
    BuildReport report;
};

BuiltScene buildScene(const ScenarioSpec& spec);

}  // namespace agedem::scene
