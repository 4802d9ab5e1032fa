#include <agedem/engine/Packing.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace agedem::engine;

namespace {
void print(const char* name, const PackingStats& s) {
    std::printf(
        "%s: n=%zu por=%.4f jamPor=%.4f rmean=%.3g scale=%.4f maxOv=%.2e meanOv=%.2e wallOv=%.2e "
        "Z=%.2f rattl=%.3f stressIso=%.3f fabIso=%.3f ratio=%.2e it=%ld rebuild=%ld conv=%d "
        "t=%.2fs\n",
        name, s.count, s.porosity, s.jammedPorosity, s.meanRadius, s.radiusScale,
        s.maxOverlapFraction, s.meanOverlapFraction, s.maxWallOverlapFraction, s.meanCoordination,
        s.rattlerFraction, s.stressIsotropy, s.fabricIsotropy, s.finalForceRatio, s.iterations,
        s.neighbourRebuilds, int(s.converged), s.wallSeconds);
}
}  // namespace

TEST(Packing, Explore) {
    PackingSpec spec;
    BoxDomain box;
    box.lo = Vec3::Zero();
    box.hi = Vec3(12, 12, 12);
    spec.domain = box;
    spec.radius = RadiusField::uniform(0.5, 0.2);
    spec.count = std::getenv("N") ? std::strtoul(std::getenv("N"), nullptr, 10) : 2000;
    if (std::getenv("JO")) spec.jammedOverlap = std::atof(std::getenv("JO"));
    const double L = std::cbrt(static_cast<double>(spec.count) * 0.55 / 0.62 * 4.0);
    box.hi = Vec3(L, L, L);
    spec.domain = box;
    const PackingResult r = generatePacking(spec);
    print("box2000", r.stats);
}
