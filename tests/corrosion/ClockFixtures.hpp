#pragma once
#include <agedem/test/Blocks.hpp>
// A small bonded block under a servo platen for the clock tests (pattern of
// tests/engine/SystemTest.cpp servoBlock), with strengths drawn for stress-corrosion runs.
#include <agedem/corrosion/Clock.hpp>
#include <agedem/engine/Simulation.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace agedem::test {

/// n x n x n bonded block of spheres of radius r (m, 10 um unless given) between a fixed bottom
/// wall (0) and a servo lid (1) pushing with `target` N. Tensile strengths uniform in
/// [0.8, 1.2] x `sigmaCMean` Pa, shear strengths 10 x sigmaCMean (shear never governs here).
inline engine::Simulation clockBlock(int n, double target, double sigmaCMean,
                                     std::uint64_t seed = 11, double r = 1e-5) {
    using namespace engine;
    Simulation sim;
    // Neighbours start 2 % of r apart (touching, slightly overlapping spheres would leave
    // contact prestress that dominates the bond stresses, and the block would dilate as bonds
    // corrode), so the bonds carry the platen load only.
    agedem::test::buildBondedBlock(
        sim, n, n, n, r, seed,
        {.jitter = 0.02, .spacing = 2.02, .baseHeight = 1.02, .radiusSpread = 0.0});
    PortableRng rng(seed + 1000);
    BondStore& bs = *sim.bonds();
    for (std::size_t b = 0; b < bs.size(); ++b) {
        bs.sigmaC[b] = sigmaCMean * (0.8 + 0.4 * rng.uniform());
        bs.tauC[b] = 10.0 * sigmaCMean;
    }
    agedem::test::addServoPlatens(sim, r, target);
    return sim;
}

/// The calibrated clock scene, chosen so that one run shows an early creep-like phase, an
/// avalanche and a tail within endTime:
///
/// * clockBlock(4, 0.5 N, 70 MPa): 4x4x4 spheres, 144 bonds. At the t = 0 equilibrium the peak
///   tensile rim stresses (docs/physics.md, "Bond law": sigma, axial + bending) stay below the
///   weakest strength of sigma_c ~ U(0.8, 1.2) x 70 MPa, so no bond breaks at load application;
///   the spread orders the failures.
/// * beta2 = 20 (the middle row of the table in docs/physics.md, "Analytic oracles"),
///   sigma_a = 2 MPa (only bonds in clear tension corrode), beta1 = 1e-10 m/s: the most loaded
///   bonds fail within the first output intervals and the rest follow over endTime = 1000 s, so
///   the platens approach monotonically by far more than the servo displacement noise
///   (displacementNoise()). A beta1 ten times smaller leaves almost no failures; three times
///   larger breaks most of the failing bonds before the first sample.
/// * Relaxation: ratio 1e-4 (psc.fis, docs/physics.md, "PSC step control"); output every 100 s.
struct ClockScene {
    static constexpr int kN = 4;
    static constexpr double kLoad = 0.5;             ///< N on the servo lid
    static constexpr double kSigmaCMean = 7e7;       ///< Pa
    static constexpr double kServoTolerance = 1e-4;  ///< clockBlock's servo tolerance
    corrosion::CorrosionLaw law;
    corrosion::ClockSettings settings;
    ClockScene() {
        law.beta1 = 1e-10;
        law.beta2 = 20.0;
        law.activationStress = 2e6;
        settings.endTime = 1000.0;
        for (int k = 1; k <= 10; ++k) settings.outputTimes.push_back(100.0 * k);
        settings.relax.ratio = 1e-4;
        settings.relax.maxCycles = 200000;
        settings.event.loadModel = corrosion::LoadModelKind::FrozenLoad;
        settings.event.integrator.reequilibrationFraction = 0.1;
    }
    static engine::Simulation block() { return clockBlock(kN, kLoad, kSigmaCMean); }
    corrosion::ClockReport run() const {
        engine::Simulation sim = block();
        return corrosion::runClock(sim, law, settings);
    }
};

/// Platen displacement noise allowed between two samples (m): twice the servo tolerance times
/// the load over the block's secant stiffness, computed on the scene (load -> 1.01 x load).
inline double displacementNoise() {
    engine::Simulation sim = ClockScene::block();
    engine::RelaxSettings rs;
    rs.ratio = 1e-4;
    rs.maxCycles = 200000;
    sim.relax(rs);
    const double z0 = sim.wall(1).point.z();
    sim.setServoTarget(1.01 * ClockScene::kLoad);
    sim.relax(rs);
    const double stiffness = 0.01 * ClockScene::kLoad / std::abs(z0 - sim.wall(1).point.z());
    return 2.0 * ClockScene::kServoTolerance * ClockScene::kLoad / stiffness;
}

/// max over output times of |conv - conv_ref| / conv_ref(final): the convergence-curve error.
inline double curveError(const corrosion::ClockReport& r, const corrosion::ClockReport& ref) {
    double e = 0.0;
    const std::size_t n = std::min(r.samples.size(), ref.samples.size());
    for (std::size_t k = 1; k < n; ++k)
        e = std::max(e, std::abs(r.samples[k].convergence - ref.samples[k].convergence));
    return e / std::abs(ref.samples.back().convergence);
}

/// max over failures of |t_a - scaleB t_b| / t_a: how far the failure times of two runs with the
/// same failures drift apart (failures at t = 0, at load application, are skipped).
inline double worstFailureTimeDifference(const std::vector<engine::BondFailure>& a,
                                         const std::vector<engine::BondFailure>& b,
                                         double scaleB = 1.0) {
    double worst = 0.0;
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
        if (a[k].time > 0.0)
            worst = std::max(worst, std::abs(a[k].time - scaleB * b[k].time) / a[k].time);
    return worst;
}

/// One row of a convergence ladder.
struct LadderRow {
    std::string setting;
    corrosion::ClockReport report;
    double error = 0.0;
};

/// The scene's settings for the event clock at re-equilibration fraction eps.
inline corrosion::ClockSettings eventSettings(double eps) {
    corrosion::ClockSettings s = ClockScene().settings;
    s.kind = corrosion::ClockKind::Event;
    s.event.integrator.reequilibrationFraction = eps;
    return s;
}

/// The scene's settings for the stepped clock: fixed step dt, or automatic (dt <= 0) with
/// autoFraction f and doublingInterval round(1/f), so that dt still doubles only after ~one
/// estimated time to failure has elapsed (with PSC's 0.25 / 4 the doubling, not the fraction,
/// sets the error: fraction 1/16 at interval 4 is as far off as 1/4).
inline corrosion::ClockSettings steppedSettings(double dt, double f = 0.25) {
    corrosion::ClockSettings s = ClockScene().settings;
    s.kind = corrosion::ClockKind::Stepped;
    s.stepped.automatic = dt <= 0.0;
    s.stepped.fixedStep = dt;
    s.stepped.autoFraction = f;
    s.stepped.doublingInterval = static_cast<int>(std::lround(1.0 / f));
    s.stepped.relaxBlock = 0;  // agedem's relaxation: these runs are about step control
    return s;
}

/// Runs the scene with settings s and measures its curve error against ref.
inline LadderRow ladderRow(std::string name, const corrosion::ClockSettings& s,
                           const corrosion::ClockReport& ref) {
    ClockScene c;
    c.settings = s;
    LadderRow row{std::move(name), c.run(), 0.0};
    row.error = curveError(row.report, ref);
    return row;
}

inline void printLadder(const char* title, const std::vector<LadderRow>& rows) {
    std::printf("%s\n%-22s %6s %9s %8s %8s %8s %11s %10s\n", title, "setting", "fail", "relax",
                "relax/f", "cycles", "wall s", "conv(T) m", "error");
    for (const LadderRow& row : rows) {
        const corrosion::ClockReport& r = row.report;
        const std::size_t f = r.samples.back().failures;
        std::printf("%-22s %6zu %9zu %8.1f %8ld %8.2f %11.4e %10.3e\n", row.setting.c_str(), f,
                    r.relaxations, f ? double(r.relaxations) / double(f) : 0.0, r.relaxCycles,
                    r.wallSeconds, r.samples.back().convergence, row.error);
    }
    std::fflush(stdout);
}

}  // namespace agedem::test
