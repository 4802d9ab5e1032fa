// The event clock's load models between equilibria: refilled from every equilibrium, and (the
// learned redistribution, LoadRedistribution.hpp) learned over the window that ends there.
#include "ClockCommon.hpp"

#include <agedem/corrosion/CvodeSession.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace agedem::corrosion::detail {

const BondLoadModel& EventModels::active(LoadModelKind kind) const {
    switch (kind) {
        case LoadModelKind::FrozenLoad:
            return frozenLoad;
        case LoadModelKind::LearnedRedistribution:
            return redistribution;
        default:
            return frozenDeformation;
    }
}

void EventModels::refill(const ClockRun& run) {
    const engine::Simulation& sim = run.sim;
    const engine::BondStore& bs = *sim.bonds();
    bonds.assignFrom(bs);
    const std::size_t n = bonds.size();
    const LoadModelKind kind = run.settings.event.loadModel;
    if (kind == LoadModelKind::FrozenLoad) {
        frozenLoad.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const auto b = static_cast<engine::BondIndex>(i);
            const engine::pbond::Deformation d =
                bs.isActive(b) ? sim.bondDeformation(b) : engine::pbond::Deformation{0, 0, 0, 0};
            frozenLoad.assignFromDeformation(i, d, bs.radius[i], bs.knBar[i], bs.ksBar[i]);
        }
        return;
    }
    FrozenDeformation& fd =
        kind == LoadModelKind::LearnedRedistribution ? redistribution.frozen : frozenDeformation;
    std::vector<engine::pbond::Deformation> deformation(n, engine::pbond::Deformation{0, 0, 0, 0});
    std::vector<engine::pbond::Stress> actual(n, engine::pbond::Stress{0.0, 0.0});
    for (std::size_t i = 0; i < n; ++i) {
        const auto b = static_cast<engine::BondIndex>(i);
        if (!bs.isActive(b)) continue;
        deformation[i] = sim.bondDeformation(b);
        actual[i] = engine::pbond::stressFromDeformation(deformation[i], bs.radius[i], bs.knBar[i],
                                                         bs.ksBar[i]);
    }
    const std::vector<double> d = CorrodingBonds::diametersOf(bs);
    LearnedRedistribution& lr = redistribution;
    if (kind == LoadModelKind::LearnedRedistribution && lr.rhoSigma.size() == n &&
        logger()->should_log(spdlog::level::debug))
        logModelError(run, actual, d);
    fd.resize(n);
    for (std::size_t i = 0; i < n; ++i) fd.assign(i, deformation[i], bs.knBar[i], bs.ksBar[i]);
    if (kind != LoadModelKind::LearnedRedistribution) return;

    // Learn the redistribution over the window that ends at this equilibrium, then make this
    // equilibrium the model's reference (LoadRedistribution.hpp).
    lr.resize(n);  // rho starts at 0 (frozen deformation) until a window is learned
    bool startWindow = !learner.hasWindow();
    if (!startWindow) {
        const auto& failures = sim.failures();
        const bool broken =
            std::any_of(failures.begin() + static_cast<std::ptrdiff_t>(windowFailureIndex),
                        failures.end(), [](const engine::BondFailure& f) {
                            return f.cause != engine::FailureCause::Implosion;
                        });
        if (broken && run.settings.event.keepLearnedAfterBreak) {
            // The window is not learned from, but the sensitivities of the last learned one
            // stay in force (docs/physics.md, "Learned redistribution", after a break).
            startWindow = true;
            ++windowsDiscarded;
        } else {
            startWindow = learner.learn(actual, d, bonds.intact, run.convergenceNow(), broken, lr);
            if (startWindow) {
                ++(broken ? windowsDiscarded : windowsLearned);
                hasLearned = !broken;
            }
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        lr.diameter[i] = d[i];
        const bool corroding = bonds.intact[i] && run.law.isActive(actual[i].sigma);
        lr.shedWeight[i] =
            corroding ? actual[i].sigma * engine::pbond::section(0.5 * d[i]).area : 0.0;
    }
    lr.indexContributors();
    markWatched(run, actual);
    if (startWindow) {
        learner.startWindow(lr.frozen, d, lr.shedWeight, run.convergenceNow());
        windowFailureIndex = sim.failures().size();
    }
}

/// The redistribution model has nothing learned at the start and after a discarded window:
/// frozen deformation is its fallback, so that interval ends early (eps x learningFraction) to
/// learn from a short window instead of running a long one on the biased model.
double EventModels::triggerFraction(const EventClockSettings& ev) const {
    if (ev.loadModel != LoadModelKind::LearnedRedistribution || hasLearned) return -1.0;
    return ev.integrator.reequilibrationFraction * ev.learningFraction;
}

/// Debug log: how wrong the model was at the end of the interval it just predicted (still the
/// previous equilibrium's model), as the error of the log corrosion rate,
/// beta2 |sigma - sigma_model| / sigma_c (paper Eq. 1), worst over the bonds that corroded.
void EventModels::logModelError(const ClockRun& run, std::span<const engine::pbond::Stress> actual,
                                std::span<const double> d) const {
    const LearnedRedistribution& lr = redistribution;
    lr.prepare(shedTrial(*run.sim.bonds(), d));
    double worst = 0.0;
    std::size_t worstBond = 0;
    for (std::size_t i = 0; i < actual.size(); ++i) {
        if (!bonds.intact[i] || !(lr.shedWeight[i] > 0.0)) continue;
        const double e =
            run.law.beta2 * std::abs(actual[i].sigma - lr.stress(i, d[i]).sigma) / bonds.sigmaC[i];
        if (e > worst) {
            worst = e;
            worstBond = i;
        }
    }
    logger()->debug("clock: t = {} s: model log-rate error {:.3g} (bond {})", run.sim.time(), worst,
                    worstBond);
}

/// Watches the bonds below sigma_a that the learned response could take to sigma_a or to a
/// strength limit before the next equilibrium: at most every corroding bond's whole load (the
/// sum of the shed weights) can be shed.
void EventModels::markWatched(const ClockRun& run, std::span<const engine::pbond::Stress> actual) {
    const CorrosionLaw& law = run.law;
    const LearnedRedistribution& lr = redistribution;
    const std::size_t n = actual.size();
    double shedMax = 0.0;
    for (const double w : lr.shedWeight) shedMax += w;
    bonds.watch.assign(n, 0);
    std::size_t watched = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!bonds.intact[i] || law.isActive(actual[i].sigma)) continue;
        const double sigmaMax = actual[i].sigma + std::max(0.0, lr.rhoSigma[i]) * shedMax;
        const double tauMax = actual[i].tau + std::max(0.0, lr.rhoTau[i]) * shedMax;
        if (law.isActive(sigmaMax) || sigmaMax >= bonds.sigmaC[i] || tauMax >= bonds.tauC[i]) {
            bonds.watch[i] = 1;
            ++watched;
        }
    }
    logger()->debug("clock: t = {} s: {} bonds watched", run.sim.time(), watched);
}

std::vector<double> shedTrial(const engine::BondStore& bonds, std::span<const double> d) {
    std::vector<double> trial(d.begin(), d.end());
    for (std::size_t i = 0; i < trial.size(); ++i)
        if (!bonds.isActive(static_cast<engine::BondIndex>(i))) trial[i] = 0.0;
    return trial;
}

}  // namespace agedem::corrosion::detail
