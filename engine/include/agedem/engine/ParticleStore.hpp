#pragma once
/// Spherical particles, one array per property (structure of arrays).

#include <agedem/engine/Types.hpp>

#include <vector>

namespace agedem::engine {

namespace detail {
struct StateIo;  // checkpoint serialization (engine/src/Serialization.cpp)
}

/// Structure-of-arrays particle storage. Every array has size() entries; index i of every
/// array describes the same particle. Vectors are Eigen 3-vectors stored contiguously.
class ParticleStore {
  public:
    /// Adds a particle and returns its storage index.
    /// @param position centre, m
    /// @param radius   radius, m (> 0)
    /// @param density  mass density, kg/m^3 (> 0); sets the physical mass and moment of inertia
    ParticleIndex add(const Vec3& position, double radius, double density);

    std::size_t size() const { return m_position.size(); }
    bool empty() const { return m_position.empty(); }

    /// Removes the particles whose flag is true, keeping the order of the rest.
    /// Returns the old-index -> new-index map (kRemoved for deleted ones).
    std::vector<ParticleIndex> removeIf(const std::vector<bool>& remove);
    static constexpr ParticleIndex kRemoved = 0xffffffffu;

    // Accessors (public SoA columns; the engine's hot loops read them directly).
    std::vector<ParticleId>& id() { return m_id; }
    const std::vector<ParticleId>& id() const { return m_id; }
    std::vector<Vec3>& position() { return m_position; }  ///< m
    const std::vector<Vec3>& position() const { return m_position; }
    std::vector<Vec3>& velocity() { return m_velocity; }  ///< m/s
    const std::vector<Vec3>& velocity() const { return m_velocity; }
    std::vector<Vec3>& angularVelocity() { return m_angularVelocity; }  ///< rad/s
    const std::vector<Vec3>& angularVelocity() const { return m_angularVelocity; }
    std::vector<Vec3>& force() { return m_force; }  ///< N, net force
    const std::vector<Vec3>& force() const { return m_force; }
    std::vector<Vec3>& torque() { return m_torque; }  ///< N m, net torque
    const std::vector<Vec3>& torque() const { return m_torque; }
    std::vector<double>& radius() { return m_radius; }  ///< m
    const std::vector<double>& radius() const { return m_radius; }
    std::vector<double>& mass() { return m_mass; }  ///< kg (physical)
    const std::vector<double>& mass() const { return m_mass; }
    /// Moment of inertia of a solid sphere, 2/5 m R^2, kg m^2 (physical).
    std::vector<double>& inertia() { return m_inertia; }
    const std::vector<double>& inertia() const { return m_inertia; }
    /// 1 = kinematic: the particle ignores forces and moves with its prescribed velocity (zero
    /// by default: a clamped boundary); 0 = free.
    std::vector<std::uint8_t>& fixed() { return m_fixed; }
    const std::vector<std::uint8_t>& fixed() const { return m_fixed; }

    /// Storage index of a stable id, or kRemoved. O(log n) (ids are increasing in storage order).
    ParticleIndex indexOf(ParticleId pid) const;

  private:
    friend struct detail::StateIo;
    std::vector<ParticleId> m_id;
    std::vector<Vec3> m_position, m_velocity, m_angularVelocity, m_force, m_torque;
    std::vector<double> m_radius, m_mass, m_inertia;
    std::vector<std::uint8_t> m_fixed;
    ParticleId m_nextId = 0;
};

}  // namespace agedem::engine
