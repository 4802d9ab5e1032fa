/// Packing domains (box, z-cylinder, hemisphere) as intersections of soft boundaries, and the
/// nominal radius fields.

#include "PackingDetail.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace agedem::engine {

namespace detail {

namespace {

Boundary plane(const Vec3& p, const Vec3& n) {
    Boundary b;
    b.kind = Boundary::Kind::Plane;
    b.point = p;
    b.normal = n;
    return b;
}

}  // namespace

std::vector<Boundary> boundariesOf(const PackingDomain& domain) {
    std::vector<Boundary> out;
    if (const auto* box = std::get_if<BoxDomain>(&domain)) {
        for (int k = 0; k < 3; ++k) {
            out.push_back(plane(box->lo, Vec3::Unit(k)));
            out.push_back(plane(box->hi, -Vec3::Unit(k)));
        }
    } else if (const auto* cyl = std::get_if<CylinderDomain>(&domain)) {
        Boundary side;
        side.kind = Boundary::Kind::CylinderInside;
        side.point = cyl->centre;
        side.radius = cyl->radius;
        out.push_back(side);
        const Vec3 half(0.0, 0.0, 0.5 * cyl->height);
        out.push_back(plane(cyl->centre - half, Vec3::UnitZ()));
        out.push_back(plane(cyl->centre + half, -Vec3::UnitZ()));
    } else {
        // A hemisphere is the intersection of a ball and a half-space.
        const auto& h = std::get<HemisphereDomain>(domain);
        Boundary dome;
        dome.kind = Boundary::Kind::SphereInside;
        dome.point = h.centre;
        dome.radius = h.radius;
        out.push_back(dome);
        out.push_back(plane(h.centre, h.domeUp ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ())));
    }
    return out;
}

void boundingBox(const PackingDomain& domain, Vec3& lo, Vec3& hi) {
    if (const auto* box = std::get_if<BoxDomain>(&domain)) {
        lo = box->lo;
        hi = box->hi;
    } else if (const auto* cyl = std::get_if<CylinderDomain>(&domain)) {
        const Vec3 e(cyl->radius, cyl->radius, 0.5 * cyl->height);
        lo = cyl->centre - e;
        hi = cyl->centre + e;
    } else {
        const auto& h = std::get<HemisphereDomain>(domain);
        const Vec3 e = Vec3::Constant(h.radius);
        lo = h.centre - e;
        hi = h.centre + e;
        if (h.domeUp)
            lo[2] = h.centre[2];
        else
            hi[2] = h.centre[2];
    }
}

}  // namespace detail

using detail::Boundary;

double domainVolume(const PackingDomain& domain) {
    if (const auto* box = std::get_if<BoxDomain>(&domain)) return (box->hi - box->lo).prod();
    if (const auto* cyl = std::get_if<CylinderDomain>(&domain))
        return std::numbers::pi * cyl->radius * cyl->radius * cyl->height;
    const auto& h = std::get<HemisphereDomain>(domain);
    return 2.0 / 3.0 * std::numbers::pi * h.radius * h.radius * h.radius;
}

bool domainContains(const PackingDomain& domain, const Vec3& x, double margin) {
    for (const Boundary& b : detail::boundariesOf(domain)) {
        Vec3 inward = Vec3::Zero();
        if (b.distance(x, inward) < margin) return false;
    }
    return true;
}

Vec3 hemispherePole(const HemisphereDomain& h) {
    detail::checkPositive("packing.hemisphere.radius", h.radius);
    return h.centre + (h.domeUp ? h.radius : -h.radius) * Vec3::UnitZ();
}

RadiusField RadiusField::uniform(double radius, double relativeSpread) {
    RadiusField f;
    f.kind = Kind::Uniform;
    f.radius = radius;
    f.relativeSpread = relativeSpread;
    return f;
}

RadiusField RadiusField::radial(const Vec3& origin, double nearRadius, double farRadius,
                                double length, double exponent, double relativeSpread) {
    RadiusField f;
    f.kind = Kind::Radial;
    f.origin = origin;
    f.nearRadius = nearRadius;
    f.farRadius = farRadius;
    f.length = length;
    f.exponent = exponent;
    f.relativeSpread = relativeSpread;
    return f;
}

RadiusField RadiusField::planar(const Vec3& origin, const Vec3& normal, double nearRadius,
                                double farRadius, double length, double exponent,
                                double relativeSpread) {
    RadiusField f = radial(origin, nearRadius, farRadius, length, exponent, relativeSpread);
    f.kind = Kind::Planar;
    f.normal = normal;
    return f;
}

double RadiusField::at(const Vec3& x) const {
    if (kind == Kind::Uniform) return radius;
    const double dist = kind == Kind::Radial ? (x - origin).norm()
                                             : std::abs((x - origin).dot(normal.normalized()));
    const double t = std::min(dist / length, 1.0);
    return nearRadius + (farRadius - nearRadius) * std::pow(t, exponent);
}

double RadiusField::minRadius() const {
    return kind == Kind::Uniform ? radius : std::min(nearRadius, farRadius);
}
double RadiusField::maxRadius() const {
    return kind == Kind::Uniform ? radius : std::max(nearRadius, farRadius);
}

}  // namespace agedem::engine
