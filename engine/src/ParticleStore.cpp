#include <agedem/engine/ParticleStore.hpp>

#include <algorithm>
#include <numbers>

namespace agedem::engine {

ParticleIndex ParticleStore::add(const Vec3& position, double radius, double density) {
    requireFinite("particle.position.x", position.x());
    requireFinite("particle.position.y", position.y());
    requireFinite("particle.position.z", position.z());
    requirePositive("particle.radius", radius);
    requirePositive("particle.density", density);
    const double mass = density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    m_id.push_back(m_nextId++);
    m_position.push_back(position);
    m_velocity.push_back(Vec3::Zero());
    m_angularVelocity.push_back(Vec3::Zero());
    m_force.push_back(Vec3::Zero());
    m_torque.push_back(Vec3::Zero());
    m_radius.push_back(radius);
    m_mass.push_back(mass);
    m_inertia.push_back(0.4 * mass * radius * radius);  // solid sphere
    m_fixed.push_back(0);
    return static_cast<ParticleIndex>(m_position.size() - 1);
}

std::vector<ParticleIndex> ParticleStore::removeIf(const std::vector<bool>& remove) {
    if (remove.size() != size()) throw ParameterError("particles.removeIf: mask size mismatch");
    std::vector<ParticleIndex> map(size(), kRemoved);
    std::size_t out = 0;
    for (std::size_t in = 0; in < size(); ++in) {
        if (remove[in]) continue;
        map[in] = static_cast<ParticleIndex>(out);
        if (out != in) {
            m_id[out] = m_id[in];
            m_position[out] = m_position[in];
            m_velocity[out] = m_velocity[in];
            m_angularVelocity[out] = m_angularVelocity[in];
            m_force[out] = m_force[in];
            m_torque[out] = m_torque[in];
            m_radius[out] = m_radius[in];
            m_mass[out] = m_mass[in];
            m_inertia[out] = m_inertia[in];
            m_fixed[out] = m_fixed[in];
        }
        ++out;
    }
    m_id.resize(out);
    m_position.resize(out);
    m_velocity.resize(out);
    m_angularVelocity.resize(out);
    m_force.resize(out);
    m_torque.resize(out);
    m_radius.resize(out);
    m_mass.resize(out);
    m_inertia.resize(out);
    m_fixed.resize(out);
    return map;
}

ParticleIndex ParticleStore::indexOf(ParticleId pid) const {
    const auto it = std::lower_bound(m_id.begin(), m_id.end(), pid);
    if (it == m_id.end() || *it != pid) return kRemoved;
    return static_cast<ParticleIndex>(it - m_id.begin());
}

}  // namespace agedem::engine
