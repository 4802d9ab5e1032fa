#pragma once
/// Basic types shared by every engine module.
/// Units: SI throughout (m, kg, s, N, N m, Pa, rad).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace agedem::engine {

using Vec3 = Eigen::Vector3d;

/// Storage index of a particle (position in the SoA arrays). Changes only when the store is
/// compacted; use ParticleId for anything that must survive that.
using ParticleIndex = std::uint32_t;
/// Stable particle identifier, assigned once at creation and never reused.
using ParticleId = std::int64_t;
/// Storage index of a bond.
using BondIndex = std::uint32_t;
/// Stable bond identifier.
using BondId = std::int64_t;

/// Thrown for invalid parameters given to the engine API. The message names the parameter.
class ParameterError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

/// The one message agedem gives for a rejected value: "NAME: WHAT, got VALUE" (VALUE as an
/// std::ostream prints it). Every validation in agedem words its errors through this, so that
/// each names the key and shows what it got.
std::string rejection(std::string_view name, std::string_view what, double value);
std::string rejection(std::string_view name, std::string_view what, std::int64_t value);
/// Throws ParameterError(rejection(name, what, value)) unless ok.
void require(bool ok, std::string_view name, std::string_view what, double value);

/// Throws ParameterError("name: must be > 0 and finite, got v") unless value > 0 and finite.
void requirePositive(const std::string& name, double value);
/// Throws ParameterError unless value >= 0 and finite.
void requireNonNegative(const std::string& name, double value);
/// Throws ParameterError unless value is finite.
void requireFinite(const std::string& name, double value);

}  // namespace agedem::engine
