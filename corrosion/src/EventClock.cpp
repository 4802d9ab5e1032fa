// The event clock (docs/physics.md, "Event clock"): between equilibria one DiameterIntegrator
// advances the corroding bond diameters to the next failure, re-equilibration trigger or output
// time; there the clock writes the diameters back, breaks the failed bonds, relaxes, refills the
// load model and re-initialises the integrator.
#include "ClockCommon.hpp"

#include <agedem/corrosion/CvodeSession.hpp>

#include <spdlog/spdlog.h>
#include <agedem/corrosion/DiameterIntegrator.hpp>

#include <algorithm>
#include <chrono>

namespace agedem::corrosion::detail {

namespace {

/// Writes the integrated diameters back as bond radii (only where they changed).
void writeDiameters(engine::Simulation& sim, std::span<const double> d) {
    const engine::BondStore& bs = *sim.bonds();
    for (std::size_t i = 0; i < d.size(); ++i) {
        const auto b = static_cast<engine::BondIndex>(i);
        if (bs.isActive(b) && 0.5 * d[i] != bs.radius[i]) sim.setBondRadius(b, 0.5 * d[i]);
    }
}

/// Breaks every bond the integrator reports failed, with its cause.
void breakFailed(engine::Simulation& sim, const std::vector<CorrosionFailure>& failures) {
    for (const CorrosionFailure& f : failures) {
        if (!sim.bonds()->isActive(f.bond)) continue;
        sim.breakBond(f.bond, f.cause());
        logger()->debug(
            "clock: t = {} s: bond {} failed ({}), D = {} m, "
            "sigma = {} Pa, tau = {} Pa",
            f.time, f.bond, engine::toString(f.cause()), f.diameter, f.sigma, f.tau);
    }
}

bool onlyImplosions(const std::vector<CorrosionFailure>& failures) {
    return std::all_of(failures.begin(), failures.end(), [](const CorrosionFailure& f) {
        return f.limit == FailureLimit::Implosion;
    });
}

/// Output sample at time t predicted from the last equilibrium (EventClockSettings::
/// predictOutputs): the platen is still where that equilibrium left it, so the learned platen
/// response to the load shed since then is added (bonds broken since count as fully shed).
void recordPredicted(ClockRun& run, double t, const EventModels& m, std::span<const double> d) {
    if (!run.outputDue(t)) return;
    ConvergenceSample s = run.sample(run.nextTarget());
    s.convergence +=
        m.redistribution.rhoPlaten * m.redistribution.shedLoad(shedTrial(*run.sim.bonds(), d));
    run.recordOutput(s);
}

}  // namespace

void runEventClock(ClockRun& run) {
    engine::Simulation& sim = run.sim;
    const EventClockSettings& ev = run.settings.event;
    EventModels models;
    const bool predictOutputs =
        ev.predictOutputs && ev.loadModel == LoadModelKind::LearnedRedistribution;
    const BondLoadModel& model = models.active(ev.loadModel);
    if (run.resume)
        models.load(run.resume->eventModels);  // as refilled at the clean point resumed from
    else
        models.refill(run);
    // One integrator for the whole run: bond slots never move during a run.
    DiameterIntegrator integrator(run.law, models.bonds, model, ev.integrator);
    integrator.reinit(sim.time(), CorrodingBonds::diametersOf(*sim.bonds()),
                      models.triggerFraction(ev));
    if (run.resume) integrator.restoreStats(run.resume->report.integrator);
    // Clean point (docs/checkpoints.md, "Clock state"): the models are refilled and CVODE is
    // re-initialised from the simulation's diameters, so a resumed run re-creates this state.
    const auto cleanPoint = [&] {
        return run.cleanPoint([&](ClockResumeState& s) {
            s.report.integrator = integrator.stats();
            s.eventModels = models.save();
        });
    };
    const bool pausedAtStart = cleanPoint();
    double advanceSeconds = 0.0, refillSeconds = 0.0;
    const auto finish = [&] {
        run.report.integrator = integrator.stats();
        run.report.windowsLearned = models.windowsLearned;
        run.report.windowsDiscarded = models.windowsDiscarded;
        logger()->info(
            "clock: {:.3f} s advancing the diameters, {:.3f} s refilling the load "
            "model",
            advanceSeconds, refillSeconds);
        if (ev.loadModel == LoadModelKind::LearnedRedistribution)
            logger()->info("clock: redistribution learned over {} windows ({} discarded)",
                           models.windowsLearned, models.windowsDiscarded);
    };
    if (pausedAtStart) {
        finish();
        return;
    }
    // End of the open failure window (EventClockSettings::failureWindow); < 0 when none is open.
    double windowEnd = -1.0;
    for (;;) {
        // Nothing corroding: ask for +inf, so that the integrator reports Quiescent (or the
        // failures pending at the current time) without ever constructing a CVODE session.
        double target = integrator.corrodingCount() == 0 ? kInf : run.nextTarget();
        if (windowEnd >= 0.0) target = std::min(target, windowEnd);
        const auto advanceStart = std::chrono::steady_clock::now();
        AdvanceResult res;
        try {
            res = integrator.advance(target);
        } catch (const SolverError& e) {
            // The integration cannot go on (a rate too fast to resolve at this t, a diameter
            // that is no longer finite): the run ends as after a failed relaxation, its curve
            // up to the last equilibrium still a result (docs/physics.md, "When a run fails").
            run.endWithoutEquilibrium("diameter integration after t = " + str(sim.time()) +
                                      " s: " + e.what());
            finish();
            return;
        }
        advanceSeconds += secondsSince(advanceStart);
        ++run.report.steps;
        if (res.status == AdvanceStatus::Quiescent) {
            run.finishQuiescent("quiescent: no bond corrodes");
            break;
        }
        writeDiameters(sim, integrator.diameters());
        sim.setTime(res.time);
        switch (res.status) {
            case AdvanceStatus::Failure:
                breakFailed(sim, res.failures);
                // An imploded bond had at most lambda_imp^2 of its stiffness left (1e-4 for
                // psc.fis' 0.01), so removing it moves nothing measurable: keep integrating
                // with the frozen loads (the integrator already switched it off) and let the
                // next trigger or output time relax.
                if (!ev.relaxAfterImplosion && onlyImplosions(res.failures)) continue;
                // Failure window (docs/physics.md, "Failure windows"): the failed bonds are
                // already switched off in the integrator, as after an implosion; their load
                // reaches the neighbours at the one relaxation that closes the window.
                if (ev.failureWindow > 0.0) {
                    if (windowEnd < 0.0) windowEnd = res.time * (1.0 + ev.failureWindow);
                    if (res.time < windowEnd) continue;
                }
                break;
            case AdvanceStatus::Reequilibrate:
                logger()->debug("clock: t = {} s: re-equilibration ({} bonds shrank by eps)",
                                res.time, res.triggered.size());
                break;
            default:
                logger()->debug("clock: t = {} s: stop time", res.time);
                break;
        }
        // The end state is always relaxed: it is the run's result (final_convergence_m)
        // and what a user inspects, so it is an equilibrium, not a prediction.
        const bool windowCloses = windowEnd >= 0.0 && res.time >= windowEnd;
        if (res.status == AdvanceStatus::StopTime && predictOutputs && !windowCloses &&
            res.time < run.settings.endTime) {
            // No relaxation: the platen is still at the last equilibrium; add the learned
            // response to the load shed since then, and keep integrating (no reinit).
            recordPredicted(run, res.time, models, integrator.diameters());
            continue;
        }
        switch (res.status) {
            case AdvanceStatus::Failure:
                ++run.report.relaxationsAfterFailure;
                break;
            case AdvanceStatus::Reequilibrate:
                ++run.report.relaxationsAtTrigger;
                break;
            default:
                // A window that closes between outputs is relaxed for its failures.
                if (windowCloses && !run.outputDue(res.time) && res.time < run.settings.endTime)
                    ++run.report.relaxationsAfterFailure;
                else
                    ++run.report.relaxationsAtOutput;
                break;
        }
        windowEnd = -1.0;  // every relaxation removes the window's failures
        if (!run.relax()) {
            finish();
            return;
        }
        if (res.status == AdvanceStatus::StopTime) {
            run.recordIfOutput(res.time);
            if (res.time >= run.settings.endTime) {
                run.report.completed = true;
                run.report.message = "reached endTime";
                break;
            }
        }
        const auto refillStart = std::chrono::steady_clock::now();
        models.refill(run);
        integrator.reinit(sim.time(), CorrodingBonds::diametersOf(*sim.bonds()),
                          models.triggerFraction(ev));
        refillSeconds += secondsSince(refillStart);
        if (cleanPoint()) break;
    }
    finish();
}

}  // namespace agedem::corrosion::detail
