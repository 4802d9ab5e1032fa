#pragma once
/// Private pieces of the packing generator (not installed): parameter checks and the soft
/// boundaries a domain presents to the minimiser.

#include <agedem/engine/Packing.hpp>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace agedem::engine::detail {

[[noreturn]] inline void reject(const std::string& name, const std::string& what, double value) {
    std::ostringstream os;
    os << name << ": " << what << ", got " << value;
    throw ParameterError(os.str());
}
inline void checkPositive(const std::string& name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) reject(name, "must be > 0", v);
}
inline void checkFinite(const std::string& name, const Vec3& v) {
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(v[k])) reject(name, "must be finite", v[k]);
}
inline void checkOpenRange(const std::string& name, double v, double lo, double hi) {
    if (!(v > lo && v < hi)) {
        std::ostringstream os;
        os << "must be in (" << lo << ", " << hi << ")";
        reject(name, os.str(), v);
    }
}

/// One soft boundary of a domain. Overlap of a sphere (x, r): r - inward distance.
struct Boundary {
    enum class Kind : std::uint8_t { Plane, SphereInside, CylinderInside };
    Kind kind = Kind::Plane;
    Vec3 point = Vec3::Zero();    // plane point / sphere or cylinder centre, m
    Vec3 normal = Vec3::UnitZ();  // plane: inward unit normal
    double radius = 0.0;          // sphere / cylinder radius, m

    /// Inward distance of x from this boundary (m) and the inward unit normal at x.
    double distance(const Vec3& x, Vec3& inward) const {
        switch (kind) {
            case Kind::Plane:
                inward = normal;
                return (x - point).dot(normal);
            case Kind::SphereInside: {
                const Vec3 d = x - point;
                const double r = d.norm();
                inward = r > 0.0 ? Vec3(-d / r) : Vec3(-Vec3::UnitZ());
                return radius - r;
            }
            case Kind::CylinderInside: {
                const Vec3 d(x[0] - point[0], x[1] - point[1], 0.0);
                const double r = d.norm();
                inward = r > 0.0 ? Vec3(-d / r) : Vec3(-Vec3::UnitX());
                return radius - r;
            }
        }
        return 0.0;
    }
};

/// The boundaries whose intersection is the domain (PackingDomains.cpp).
std::vector<Boundary> boundariesOf(const PackingDomain& domain);
/// Axis-aligned bounding box of the domain.
void boundingBox(const PackingDomain& domain, Vec3& lo, Vec3& hi);

}  // namespace agedem::engine::detail
