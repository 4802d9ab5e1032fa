#include <agedem/engine/PackingCache.hpp>
#include <agedem/scene/ScenarioBuilder.hpp>
#include <agedem/surface/Carving.hpp>
#include <agedem/surface/SurfaceGenerator.hpp>

#include "Log.hpp"
#include "Packings.hpp"

#include <algorithm>
#include <numbers>

namespace agedem::scene {

using namespace agedem::engine;

namespace {

PackingSpec packingSpecOf(const ScenarioSpec& s) {
    const GeometrySpec& g = s.geometry;
    PackingSpec p;
    switch (g.shape) {
        case Shape::Cylinder:
            p.domain = CylinderDomain{Vec3(0, 0, 0.5 * g.height), g.radius, g.height};
            break;
        case Shape::Box:
            p.domain = BoxDomain{Vec3::Zero(), Vec3(g.size[0], g.size[1], g.size[2])};
            break;
        case Shape::Hemisphere:
            // The half-grain (paper section 3): the flat face, the grain's symmetry plane, rests
            // on the base at z = 0; the dome's pole at z = radius touches the servo platen.
            p.domain = HemisphereDomain{Vec3::Zero(), g.radius, true};
            break;
    }
    if (g.radiusNear) {
        // Graded away from the contact: the hemisphere's pole, or the centre of a cylinder's /
        // box's top.
        const Vec3 origin = g.shape == Shape::Hemisphere ? Vec3(0, 0, g.radius)
                            : g.shape == Shape::Box
                                ? Vec3(0.5 * g.size[0], 0.5 * g.size[1], g.size[2])
                                : Vec3(0, 0, g.height);
        p.radius = RadiusField::radial(origin, *g.radiusNear, *g.radiusFar,
                                       g.gradingLength.value_or(g.radius), 2.0, g.radiusSpread);
    } else {
        p.radius = RadiusField::uniform(g.particleRadius, g.radiusSpread);
    }
    p.count = g.count;
    p.porosity = g.porosity;
    p.seed = s.seed;
    return p;
}

}  // namespace

BuiltScene buildScene(const ScenarioSpec& s) {
    BuiltScene out;
    Simulation& sim = out.sim;
    BuildReport& rep = out.report;
    const PackingResult pack =
        generatePackingCached(packingSpecOf(s), packingCacheDir(s.geometry.packingCache));
    rep.packedParticles = pack.positions.size();
    rep.porosity = pack.stats.porosity;
    rep.packingSeconds = pack.stats.wallSeconds;
    loadPacking(pack, sim.particles(), s.geometry.density);

    double top = -1e300, bottom = 1e300;
    for (std::size_t p = 0; p < pack.positions.size(); ++p) {
        top = std::max(top, pack.positions[p].z() + pack.radii[p]);
        bottom = std::min(bottom, pack.positions[p].z() - pack.radii[p]);
    }
    // Rough top: carve with a synthesised self-affine surface (paper section 4.2). The map
    // covers the disk's diameter (or the box's larger edge); its mean plane sits datumDepth
    // below the uncarved top.
    if (s.surface) {
        const SurfaceSpec& sf = *s.surface;
        surface::PsdParameters psd;
        psd.hurst = sf.hurst;
        psd.rollOff = sf.rollOff;
        psd.shortCutoff = sf.shortCutoff;
        psd.rmsHeight = sf.rms;
        psd.size = s.geometry.shape == Shape::Box ? std::max(s.geometry.size[0], s.geometry.size[1])
                                                  : 2.0 * s.geometry.radius;
        psd.grid = sf.grid;
        const surface::HeightMap map = surface::SurfaceGenerator(psd).generate(sf.seed);
        const auto& pos = sim.particles().position();
        std::vector<double> x(pos.size()), y(pos.size()), z(pos.size());
        for (std::size_t p = 0; p < pos.size(); ++p) {
            x[p] = pos[p].x();
            y[p] = pos[p].y();
            z[p] = pos[p].z();
        }
        surface::CarveOptions co;
        co.datumZ = top - sf.datumDepth;
        if (s.geometry.shape == Shape::Box) {
            co.mapCentreX = 0.5 * s.geometry.size[0];
            co.mapCentreY = 0.5 * s.geometry.size[1];
        }
        co.rule = sf.wholeParticleRule ? surface::CarveRule::WholeParticleBelow
                                       : surface::CarveRule::CentreBelow;
        const surface::CarveResult cr =
            surface::carveParticles(x, y, z, sim.particles().radius(), map, co);
        std::vector<bool> remove(pos.size());
        for (std::size_t p = 0; p < pos.size(); ++p) remove[p] = cr.keep[p] == 0;
        sim.particles().removeIf(remove);
        rep.carvedRms = cr.envelopeRms;
        rep.surfaceRms = cr.surfaceRms;
        top = -1e300;
        for (std::size_t p = 0; p < sim.particles().size(); ++p)
            top = std::max(top, sim.particles().position()[p].z() + sim.particles().radius()[p]);
    }
    rep.particles = sim.particles().size();
    double rsum = 0.0;
    for (double r : sim.particles().radius()) rsum += r;
    rep.meanRadius = rsum / static_cast<double>(rep.particles);

    BondMaterial bm;
    bm.youngsModulus = s.bonds.youngsModulus;
    bm.stiffnessRatio = s.bonds.stiffnessRatio;
    bm.radiusMultiplier = s.bonds.radiusMultiplier;
    StrengthDistribution sd;
    sd.tensileMean = s.bonds.tensileStrength;
    sd.tensileStdDev = s.bonds.tensileStrengthSd;
    sd.shearMean = s.bonds.shearStrength;
    sd.shearStdDev = s.bonds.shearStrengthSd;
    sd.seed = s.seed;
    rep.bonds = sim.bondNeighbours(bm, pack.stats.gapTolerance, sd);

    // Particle contacts only when the scene has [contacts]; the walls always need a material.
    const ContactSpec contacts = s.contacts.value_or(ContactSpec{});
    ContactMaterial cm;
    cm.youngsModulus = contacts.youngsModulus;
    cm.stiffnessRatio = contacts.stiffnessRatio;
    cm.friction = contacts.friction;
    if (s.contacts) sim.enableContacts(cm);
    // Fixed base (the grain below the contact region, or the half-grain's symmetry plane) and
    // the servo platen on top, each with its own friction.
    ContactMaterial baseMaterial = cm;
    baseMaterial.friction =
        s.base.friction.value_or(s.geometry.shape == Shape::Hemisphere ? 0.0 : contacts.friction);
    ContactMaterial platenMaterial = cm;
    platenMaterial.friction = s.platen.friction.value_or(contacts.friction);
    Wall base;
    base.point = Vec3(0, 0, bottom);
    base.normal = Vec3::UnitZ();
    sim.addWall(base, baseMaterial);
    Wall lid;
    lid.point = Vec3(0, 0, top);
    lid.normal = -Vec3::UnitZ();
    const std::size_t lidIndex = sim.addWall(lid, platenMaterial);
    if (s.lateral) {
        // The disk's side carries the grain's circumferential stress (docs/physics.md,
        // "Lateral pressure").
        LateralPressure lp;
        lp.axisPoint = Vec3::Zero();
        lp.radius = s.geometry.radius;
        lp.pressure = s.lateral->stress;
        lp.shellDepth = s.lateral->shellDepth;
        sim.enableLateralPressure(lp);
    }
    rep.topZ = top;
    rep.contactArea = s.geometry.shape == Shape::Box
                          ? s.geometry.size[0] * s.geometry.size[1]
                          : std::numbers::pi * s.geometry.radius * s.geometry.radius;
    ServoSettings servo;
    servo.wall = lidIndex;
    servo.mode = s.platen.mode;
    servo.targetForce = s.platen.force;
    servo.gainFactor = s.platen.gain;
    servo.maxSpeed = s.platen.maxSpeedFraction * rep.meanRadius;
    servo.tolerance = s.platen.tolerance;
    sim.enableServo(servo);
    IntegratorSettings is;
    is.threads = s.threads;
    is.damping = s.damping;
    sim.setIntegrator(is);
    sim.setup();
    rep.lateralArea = sim.lateralArea();
    logger()->info(
        "scenario: {} particles ({} before carving), {} bonds, mean radius {:.3g} m, "
        "packing {:.1f} s",
        rep.particles, rep.packedParticles, rep.bonds, rep.meanRadius, rep.packingSeconds);
    return out;
}

}  // namespace agedem::scene
