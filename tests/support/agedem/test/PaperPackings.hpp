#pragma once
// The paper's packing geometries (Section 3 half-grain; Section 4.3 contact disk), shared by the
// engine tests and validation runs.
#include <agedem/engine/Packing.hpp>

#include <cstdint>

namespace agedem::test {

/// The paper's half-grain (section 3, Table 2): hemisphere of radius 0.4 mm, 13,080 particles,
/// radius graded quadratically in the distance d from the contact pole,
/// r = 6 um + 10 um (min(d / 0.4 mm, 1))^2, so 6 um at the pole and 16 um from the middle of the
/// grain (the flat-face centre, d = R) outwards; +-15 % per-particle spread. With porosity 0.40
/// this field gives 13,080 particles at radius scale ~1 and a mean radius ~10.4 um (paper:
/// 9.95 um "average radius"), see the report in tests/engine/validation/test_packing_paper.cpp.
/// The dome points down (-z) so the pole touches a bottom plate at z = -0.4 mm.
inline engine::PackingSpec paperHalfGrainSpec(std::uint64_t seed = 1) {
    engine::PackingSpec s;
    engine::HemisphereDomain h;
    h.centre = engine::Vec3::Zero();
    h.radius = 0.4e-3;  // m, Table 2
    h.domeUp = false;   // the contact with the bottom plate is at the pole z = -R
    s.domain = h;
    // Section 3: ~6 um near the contact, ~16 um in the middle of the grain. Quadratic grading
    // in the distance from the pole reaches 16 um at the flat-face centre (d = R); with it the
    // paper's 13,080 particles fill the half-grain at porosity ~0.40 with radius scale ~1.
    s.radius =
        engine::RadiusField::radial(engine::hemispherePole(h), 6e-6, 16e-6, 0.4e-3, 2.0, 0.15);
    s.count = 13080;
    s.porosity = 0.40;
    s.seed = seed;
    return s;
}

/// The paper's contact disk (section 4.3, test E): cylinder 50 um across and 6 um thick with
/// 20,583 particles of uniform +-25 % radii (PFC's usual Rmax/Rmin = 1.66). The paper's
/// "average radius 0.36 um" is incompatible with that count at a dense porosity (it implies a
/// solid fraction of 0.34); at the jammed porosity the mean radius comes out ~0.43 um. Pass
/// paperCount = false for the other reading: radius 0.36 um and the count the volume needs
/// (~36,000).
inline engine::PackingSpec paperContactDiskSpec(std::uint64_t seed = 1, bool paperCount = true) {
    engine::PackingSpec s;
    engine::CylinderDomain c;
    c.centre = engine::Vec3::Zero();
    c.radius = 25e-6;  // m: 50 um nominal contact diameter at 2.4 N (section 4.2)
    c.height = 6e-6;   // m: disk thickness before carving (section 4.3)
    s.domain = c;
    s.radius = engine::RadiusField::uniform(0.36e-6, 0.25);  // m, section 4.3 "average radius"
    s.count = paperCount ? 20583 : 0;                        // section 4.3, test E before carving
    s.porosity = 0.38;
    s.seed = seed;
    return s;
}

}  // namespace agedem::test
