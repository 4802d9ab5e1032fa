// Failure causes mean what they say and do not depend on the clock (docs/physics.md, "Failure
// causes"): on the same scripted scene the stepped and the event clock label the same failures
// alike, the stepped clock reports corrosion failures as StressCorrosion (not as the mechanical
// break of the relaxation that finds them), and a corroded bond that fails in shear is Shear.
#include "ClockFixtures.hpp"

#include <agedem/corrosion/Clock.hpp>
#include <agedem/engine/Events.hpp>

#include <gtest/gtest.h>

#include <array>
#include <map>
#include <unordered_map>

namespace {

using namespace agedem;
using namespace agedem::corrosion;
using engine::FailureCause;

TEST(FailureCause, OneRuleForEveryStrengthFailure) {
    EXPECT_EQ(engine::strengthFailureCause(true, 0.5, 1.0), FailureCause::Shear);
    EXPECT_EQ(engine::strengthFailureCause(true, 1.0, 1.0), FailureCause::Shear);
    EXPECT_EQ(engine::strengthFailureCause(false, 0.999, 1.0), FailureCause::StressCorrosion);
    EXPECT_EQ(engine::strengthFailureCause(false, 1.0, 1.0), FailureCause::Tension);
}

/// The clock scene with a scripted weakness: every third bond whose shear stress at the t = 0
/// equilibrium is significant gets a shear strength 1.25 x that stress, so that corrosion
/// (which raises tau as the section shrinks) takes it to the shear limit before the tensile one.
struct ShearScene {
    std::vector<double> tauC;  // per bond slot, Pa
    ShearScene() {
        engine::Simulation sim = test::ClockScene::block();
        engine::RelaxSettings rs;
        rs.ratio = 1e-4;
        rs.maxCycles = 200000;
        sim.relax(rs);
        const engine::BondStore& bs = *sim.bonds();
        tauC = bs.tauC;
        double tauMax = 0.0;
        for (std::size_t b = 0; b < bs.size(); ++b)
            tauMax = std::max(tauMax, sim.bondStress(static_cast<engine::BondIndex>(b)).tau);
        int k = 0;
        for (std::size_t b = 0; b < bs.size(); ++b) {
            const double tau = sim.bondStress(static_cast<engine::BondIndex>(b)).tau;
            if (tau > 0.3 * tauMax && (k++ % 3) == 0) tauC[b] = 1.25 * tau;
        }
    }
    ClockReport run(const ClockSettings& s, std::vector<engine::BondFailure>& failures,
                    std::vector<double>& tauCOut) const {
        engine::Simulation sim = test::ClockScene::block();
        sim.bonds()->tauC = tauC;
        tauCOut = tauC;
        const ClockReport r = runClock(sim, test::ClockScene().law, s);
        failures = sim.failures();
        return r;
    }
};

void expectLabelsFollowTheBondState(const std::vector<engine::BondFailure>& failures,
                                    const std::vector<double>& tauC, const char* clock) {
    for (const engine::BondFailure& f : failures) {
        SCOPED_TRACE(std::string(clock) + ": bond " + std::to_string(f.bond));
        ASSERT_GT(f.initialRadius, 0.0);
        switch (f.cause) {
            case FailureCause::Shear:
                // Recorded at the failing geometry: the shear strength is met.
                EXPECT_GE(f.tau, (1.0 - 1e-6) * tauC[static_cast<std::size_t>(f.bond)]);
                break;
            case FailureCause::StressCorrosion:
                EXPECT_LT(f.radius, f.initialRadius);
                break;
            case FailureCause::Tension:
                EXPECT_EQ(f.radius, f.initialRadius);
                break;
            case FailureCause::Implosion:
                EXPECT_LT(f.radius, f.initialRadius);
                break;
        }
    }
}

std::map<FailureCause, int> countByCause(const std::vector<engine::BondFailure>& failures) {
    std::map<FailureCause, int> n;
    for (const auto& f : failures) ++n[f.cause];
    return n;
}

TEST(FailureCause, BothClocksLabelTheSameFailuresAlike) {
    const ShearScene scene;
    ClockSettings event = test::eventSettings(0.02);
    event.event.loadModel = LoadModelKind::FrozenDeformation;
    ClockSettings stepped = test::steppedSettings(0.0, 1.0 / 16.0);
    std::vector<engine::BondFailure> fe, fs;
    std::vector<double> tauC;
    const ClockReport re = scene.run(event, fe, tauC);
    const ClockReport rs = scene.run(stepped, fs, tauC);
    ASSERT_TRUE(re.completed) << re.message;
    ASSERT_TRUE(rs.completed) << rs.message;
    expectLabelsFollowTheBondState(fe, tauC, "event");
    expectLabelsFollowTheBondState(fs, tauC, "stepped");

    const auto ne = countByCause(fe), ns = countByCause(fs);
    std::printf("event: %d stress_corrosion, %d shear, %d tension; stepped: %d, %d, %d\n",
                ne.count(FailureCause::StressCorrosion) ? ne.at(FailureCause::StressCorrosion) : 0,
                ne.count(FailureCause::Shear) ? ne.at(FailureCause::Shear) : 0,
                ne.count(FailureCause::Tension) ? ne.at(FailureCause::Tension) : 0,
                ns.count(FailureCause::StressCorrosion) ? ns.at(FailureCause::StressCorrosion) : 0,
                ns.count(FailureCause::Shear) ? ns.at(FailureCause::Shear) : 0,
                ns.count(FailureCause::Tension) ? ns.at(FailureCause::Tension) : 0);
    // The stepped clock finds its corrosion failures in the post-step relaxation: they are
    // still labelled StressCorrosion, and the scripted shear weaknesses fail as Shear in both.
    for (const auto* n : {&ne, &ns}) {
        EXPECT_GT(n->count(FailureCause::StressCorrosion), 0u);
        EXPECT_GT(n->count(FailureCause::Shear), 0u);
    }

    // Same failures, same labels: bonds that fail in both runs before the avalanche (the
    // first failures, whose order both converged clocks agree on) carry the same cause.
    std::unordered_map<engine::BondId, FailureCause> stepCause;
    for (const auto& f : fs) stepCause.emplace(f.bond, f.cause);
    const std::size_t firstFew = std::min<std::size_t>(5, fe.size());
    ASSERT_GT(firstFew, 0u);
    for (std::size_t k = 0; k < firstFew; ++k) {
        SCOPED_TRACE("event failure " + std::to_string(k) + ", bond " + std::to_string(fe[k].bond));
        ASSERT_TRUE(stepCause.count(fe[k].bond));
        EXPECT_EQ(stepCause.at(fe[k].bond), fe[k].cause);
    }
    EXPECT_EQ(fe.front().bond, fs.front().bond);
    // Across all bonds that fail in both: the labels agree (a bond's cause is a property of
    // its own state at failure, not of the clock).
    int both = 0, agree = 0;
    for (const auto& f : fe)
        if (stepCause.count(f.bond)) {
            ++both;
            agree += stepCause.at(f.bond) == f.cause;
        }
    std::printf("bonds failing in both clocks: %d, same label: %d\n", both, agree);
    EXPECT_GE(agree, (9 * both) / 10);
}

TEST(FailureCause, EverySampleCountsTheFailuresSinceLoadApplicationByCause) {
    // The counts a kept run carries for the paper's Fig. 12 at any beta1 (docs/calibration.md,
    // "Provisional fits"): at each output time they are the failure log up to it, by cause.
    const ShearScene scene;
    std::vector<engine::BondFailure> failures;
    std::vector<double> tauC;
    for (const ClockSettings& s : {test::eventSettings(0.1), test::steppedSettings(0.0)}) {
        const ClockReport r = scene.run(s, failures, tauC);
        ASSERT_TRUE(r.completed) << r.message;
        const std::size_t atLoad = r.loadApplicationFailures;
        ASSERT_GT(r.samples.back().failures, 5u);
        int causesSeen = 0;
        for (const ConvergenceSample& smp : r.samples) {
            std::array<std::size_t, engine::kFailureCauseCount> expected{};
            for (std::size_t k = atLoad; k < atLoad + smp.failures; ++k)
                ++expected[static_cast<std::size_t>(failures[k].cause)];
            EXPECT_EQ(smp.failuresByCause, expected) << "t = " << smp.time;
        }
        for (const std::size_t n : r.samples.back().failuresByCause) causesSeen += n > 0;
        EXPECT_GE(causesSeen, 2) << "the scene breaks bonds for more than one reason";
    }
}

}  // namespace
