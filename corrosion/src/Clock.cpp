// The stepped (physics.md 5.2) and event-scheduled (physics.md 5.3) clocks.
#include <agedem/corrosion/BondLoadModel.hpp>
#include <agedem/corrosion/Clock.hpp>
#include <agedem/corrosion/CvodeSession.hpp>
#include <agedem/corrosion/SteppedCorrosion.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace agedem::corrosion {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const std::string& key, const std::string& what) {
    throw engine::ParameterError("clock." + key + ": " + what);
}

/// s of wall-clock time since start.
double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string str(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

}  // namespace

void ClockSettings::validate() const {
    engine::requirePositive("clock.endTime", endTime);
    for (std::size_t k = 0; k < outputTimes.size(); ++k) {
        const double t = outputTimes[k];
        if (!(t > 0.0) || !(t <= endTime))
            fail("outputTimes", "every time must be in (0, endTime = " + str(endTime) + "], got " +
                                    str(t) + " at index " + std::to_string(k));
        if (k > 0 && !(t > outputTimes[k - 1]))
            fail("outputTimes", "must be strictly increasing, got " + str(outputTimes[k - 1]) +
                                    " then " + str(t) + " at index " + std::to_string(k));
    }
    engine::requirePositive("clock.relax.ratio", relax.ratio);
    if (relax.checkInterval <= 0)
        fail("relax.checkInterval", "must be > 0, got " + std::to_string(relax.checkInterval));
    if (relax.maxCycles <= 0)
        fail("relax.maxCycles", "must be > 0, got " + std::to_string(relax.maxCycles));
    if (kind == ClockKind::Stepped) {
        if (!stepped.automatic)
            engine::requirePositive("clock.stepped.fixedStep", stepped.fixedStep);
        if (!(stepped.autoFraction > 0.0 && stepped.autoFraction <= 1.0))
            fail("stepped.autoFraction", "must be in (0, 1], got " + str(stepped.autoFraction));
        if (stepped.doublingInterval < 1)
            fail("stepped.doublingInterval",
                 "must be >= 1, got " + std::to_string(stepped.doublingInterval));
        if (stepped.relaxBlock < 0 || stepped.relaxBlock > relax.maxCycles)
            fail("stepped.relaxBlock", "must be in [0, relax.maxCycles = " +
                                           std::to_string(relax.maxCycles) + "], got " +
                                           std::to_string(stepped.relaxBlock));
    } else {
        try {
            event.integrator.validate();
        } catch (const engine::ParameterError& e) {
            fail("event.integrator", e.what());
        }
        if (!(event.learningFraction > 0.0 && event.learningFraction <= 1.0))
            fail("event.learningFraction", "must be in (0, 1], got " + str(event.learningFraction));
    }
}

namespace {

/// Shared state of one run: relaxation bookkeeping, samples, platen reference.
class ClockRun {
  public:
    ClockRun(engine::Simulation& sim, const CorrosionLaw& law, const ClockSettings& settings)
        : m_sim(sim), m_law(law), m_settings(settings), m_servoWall(sim.servo().wall) {}

    ClockReport run() {
        const auto start = std::chrono::steady_clock::now();
        m_sim.setTime(0.0);
        const std::size_t before = m_sim.failures().size();
        // Load application (t = 0): immediate failures are mechanical.
        const engine::RelaxResult r0 = m_sim.relax(m_settings.relax);
        m_report.loadApplicationFailures = m_sim.failures().size() - before;
        m_report.loadApplicationSeconds = secondsSince(start);
        m_failuresBefore = before;
        m_failuresAfterLoad = m_sim.failures().size();
        if (!r0.converged) {
            m_report.message = "load application: " + r0.message;
        } else {
            m_report.worstServoError = m_sim.servoError();
            m_platen0 = m_sim.wall(m_servoWall).point;
            m_normal = m_sim.wall(m_servoWall).normal.normalized();
            m_report.samples.push_back(sample(0.0));
            if (m_settings.kind == ClockKind::Event)
                runEvent();
            else
                runStepped();
        }
        m_report.failures = m_sim.failures().size() - m_failuresBefore;
        m_report.wallSeconds = secondsSince(start);
        m_report.corrosionSeconds = std::max(
            0.0, m_report.wallSeconds - m_report.loadApplicationSeconds - m_report.relaxSeconds);
        logger()->info(
            "clock ({}): {} at t = {} s: {} failures, {} relaxations ({} cycles), "
            "{} steps, worst servo error {:.3g}, {:.2f} s ({:.2f} s relaxing, {:.2f} s corroding)",
            m_settings.kind == ClockKind::Event ? "event" : "stepped",
            m_report.completed ? "completed" : "stopped", m_sim.time(), m_report.failures,
            m_report.relaxations, m_report.relaxCycles, m_report.steps, m_report.worstServoError,
            m_report.wallSeconds, m_report.relaxSeconds, m_report.corrosionSeconds);
        return std::move(m_report);
    }

  private:
    /// m: servo platen displacement along its normal since the t = 0 equilibrium.
    double convergenceNow() const {
        return (m_sim.wall(m_servoWall).point - m_platen0).dot(m_normal);
    }

    ConvergenceSample sample(double t) const {
        ConvergenceSample s;
        s.time = t;
        s.convergence = convergenceNow();
        s.platenForce = m_sim.wallForce(m_servoWall);
        s.failures = m_sim.failures().size() - m_failuresAfterLoad;
        const engine::BondStore& bs = *m_sim.bonds();
        for (std::size_t b = 0; b < bs.size(); ++b)
            if (bs.isActive(static_cast<engine::BondIndex>(b))) ++s.activeBonds;
        return s;
    }

    /// Relaxes after an event/step; false (and the engine's message) if it did not converge.
    bool relax() { return relax(m_settings.relax); }
    bool relax(const engine::RelaxSettings& settings) {
        const auto start = std::chrono::steady_clock::now();
        const engine::RelaxResult r = m_sim.relax(settings);
        m_report.relaxSeconds += secondsSince(start);
        ++m_report.relaxations;
        m_report.relaxCycles += r.cycles;
        if (!r.converged) {
            m_report.message = "relaxation at t = " + str(m_sim.time()) + " s: " + r.message;
            logger()->warn("clock: {}", m_report.message);
            return false;
        }
        m_report.worstServoError = std::max(m_report.worstServoError, m_sim.servoError());
        return true;
    }

    double nextTarget() const {
        return m_nextOutput < m_settings.outputTimes.size() ? m_settings.outputTimes[m_nextOutput]
                                                            : m_settings.endTime;
    }

    /// Records the output sample if t is the next output time.
    void recordIfOutput(double t) {
        if (m_nextOutput < m_settings.outputTimes.size() &&
            t >= m_settings.outputTimes[m_nextOutput]) {
            m_report.samples.push_back(sample(m_settings.outputTimes[m_nextOutput]));
            ++m_nextOutput;
        }
    }

    /// Nothing corrodes any more: the state is final; write every remaining sample.
    void finishQuiescent(const char* why) {
        for (; m_nextOutput < m_settings.outputTimes.size(); ++m_nextOutput)
            m_report.samples.push_back(sample(m_settings.outputTimes[m_nextOutput]));
        m_report.completed = true;
        m_report.message = why;
    }

    // ---- event clock (physics.md 5.3) ----

    /// The three load models and what they learn; one of them is used (settings.event.loadModel).
    struct EventModels {
        CorrodingBonds bonds;
        FrozenDeformation frozenDeformation;
        FrozenLoad frozenLoad;
        LearnedRedistribution redistribution;
        RedistributionLearner learner;
        std::size_t windowFailureIndex = 0;  // m_sim.failures() index where the window began
        std::size_t windowsLearned = 0;
        std::size_t windowsDiscarded = 0;
        bool hasLearned = false;  // rho holds a learned window (not the 0 fallback)

        const BondLoadModel& active(LoadModelKind kind) const {
            switch (kind) {
                case LoadModelKind::FrozenLoad:
                    return frozenLoad;
                case LoadModelKind::LearnedRedistribution:
                    return redistribution;
                default:
                    return frozenDeformation;
            }
        }
    };

    /// Fills the static data and the load model from the current equilibrium.
    void refill(EventModels& m) {
        const engine::BondStore& bs = *m_sim.bonds();
        m.bonds.assignFrom(bs);
        const std::size_t n = m.bonds.size();
        const LoadModelKind kind = m_settings.event.loadModel;
        if (kind == LoadModelKind::FrozenLoad) {
            m.frozenLoad.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                const auto b = static_cast<engine::BondIndex>(i);
                const engine::pbond::Deformation d = bs.isActive(b)
                                                         ? m_sim.bondDeformation(b)
                                                         : engine::pbond::Deformation{0, 0, 0, 0};
                m.frozenLoad.assignFromDeformation(i, d, bs.radius[i], bs.knBar[i], bs.ksBar[i]);
            }
            return;
        }
        FrozenDeformation& fd = kind == LoadModelKind::LearnedRedistribution
                                    ? m.redistribution.frozen
                                    : m.frozenDeformation;
        std::vector<engine::pbond::Deformation> deformation(n,
                                                            engine::pbond::Deformation{0, 0, 0, 0});
        std::vector<engine::pbond::Stress> actual(n, engine::pbond::Stress{0.0, 0.0});
        for (std::size_t i = 0; i < n; ++i) {
            const auto b = static_cast<engine::BondIndex>(i);
            if (!bs.isActive(b)) continue;
            deformation[i] = m_sim.bondDeformation(b);
            actual[i] = engine::pbond::stressFromDeformation(deformation[i], bs.radius[i],
                                                             bs.knBar[i], bs.ksBar[i]);
        }
        const std::vector<double> d = CorrodingBonds::diametersOf(bs);
        LearnedRedistribution& lr = m.redistribution;
        if (kind == LoadModelKind::LearnedRedistribution && lr.rhoSigma.size() == n &&
            logger()->should_log(spdlog::level::debug))
            logModelError(m, actual, d);
        fd.resize(n);
        for (std::size_t i = 0; i < n; ++i) fd.assign(i, deformation[i], bs.knBar[i], bs.ksBar[i]);
        if (kind != LoadModelKind::LearnedRedistribution) return;

        // Learn the redistribution over the window that ends at this equilibrium, then make this
        // equilibrium the model's reference (LoadRedistribution.hpp).
        lr.resize(n);  // rho starts at 0 (frozen deformation) until a window is learned
        bool startWindow = !m.learner.hasWindow();
        if (!startWindow) {
            const auto& failures = m_sim.failures();
            const bool broken =
                std::any_of(failures.begin() + static_cast<std::ptrdiff_t>(m.windowFailureIndex),
                            failures.end(), [](const engine::BondFailure& f) {
                                return f.cause != engine::FailureCause::Implosion;
                            });
            startWindow = m.learner.learn(actual, d, m.bonds.intact, convergenceNow(), broken, lr);
            if (startWindow) {
                ++(broken ? m.windowsDiscarded : m.windowsLearned);
                m.hasLearned = !broken;
            }
        }
        for (std::size_t i = 0; i < n; ++i) {
            lr.diameter[i] = d[i];
            const bool corroding = m.bonds.intact[i] && m_law.isActive(actual[i].sigma);
            lr.shedWeight[i] =
                corroding ? actual[i].sigma * engine::pbond::section(0.5 * d[i]).area : 0.0;
        }
        lr.indexContributors();
        markWatched(m, actual);
        if (startWindow) {
            m.learner.startWindow(lr.frozen, d, lr.shedWeight, convergenceNow());
            m.windowFailureIndex = m_sim.failures().size();
        }
    }

    /// Debug log: how wrong the model was at the end of the interval it just predicted (still
    /// the previous equilibrium's model), as the error of the log corrosion rate,
    /// beta2 |sigma - sigma_model| / sigma_c, worst over the bonds that corroded.
    void logModelError(const EventModels& m, std::span<const engine::pbond::Stress> actual,
                       std::span<const double> d) const {
        const LearnedRedistribution& lr = m.redistribution;
        lr.prepare(shedTrial(d));
        double worst = 0.0;
        std::size_t worstBond = 0;
        for (std::size_t i = 0; i < actual.size(); ++i) {
            if (!m.bonds.intact[i] || !(lr.shedWeight[i] > 0.0)) continue;
            const double e = m_law.beta2 * std::abs(actual[i].sigma - lr.stress(i, d[i]).sigma) /
                             m.bonds.sigmaC[i];
            if (e > worst) {
                worst = e;
                worstBond = i;
            }
        }
        logger()->debug("clock: t = {} s: model log-rate error {:.3g} (bond {})", m_sim.time(),
                        worst, worstBond);
    }

    /// Watches the bonds below sigma_a that the learned response could take to sigma_a or to a
    /// strength limit before the next equilibrium: at most every corroding bond's whole load
    /// (the sum of the shed weights) can be shed.
    void markWatched(EventModels& m, std::span<const engine::pbond::Stress> actual) const {
        const LearnedRedistribution& lr = m.redistribution;
        const std::size_t n = actual.size();
        double shedMax = 0.0;
        for (const double w : lr.shedWeight) shedMax += w;
        m.bonds.watch.assign(n, 0);
        std::size_t watched = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!m.bonds.intact[i] || m_law.isActive(actual[i].sigma)) continue;
            const double sigmaMax = actual[i].sigma + std::max(0.0, lr.rhoSigma[i]) * shedMax;
            const double tauMax = actual[i].tau + std::max(0.0, lr.rhoTau[i]) * shedMax;
            if (m_law.isActive(sigmaMax) || sigmaMax >= m.bonds.sigmaC[i] ||
                tauMax >= m.bonds.tauC[i]) {
                m.bonds.watch[i] = 1;
                ++watched;
            }
        }
        logger()->debug("clock: t = {} s: {} bonds watched", m_sim.time(), watched);
    }

    /// The redistribution model has nothing learned at the start and after a discarded window:
    /// frozen deformation is its fallback, so that interval ends early (eps x learningFraction)
    /// to learn from a short window instead of running a long one on the biased model.
    double triggerFraction(const EventModels& m) const {
        const EventClockSettings& ev = m_settings.event;
        if (ev.loadModel != LoadModelKind::LearnedRedistribution || m.hasLearned) return -1.0;
        return ev.integrator.reequilibrationFraction * ev.learningFraction;
    }

    /// Diameters for LearnedRedistribution::shedLoad: bonds broken since the equilibrium -> 0.
    std::vector<double> shedTrial(std::span<const double> d) const {
        const engine::BondStore& bs = *m_sim.bonds();
        std::vector<double> trial(d.begin(), d.end());
        for (std::size_t i = 0; i < trial.size(); ++i)
            if (!bs.isActive(static_cast<engine::BondIndex>(i))) trial[i] = 0.0;
        return trial;
    }

    /// Output sample at time t predicted from the last equilibrium (EventClockSettings::
    /// predictOutputs): bonds broken since then count as fully shed.
    void recordPredicted(double t, const EventModels& m, std::span<const double> d) {
        if (m_nextOutput >= m_settings.outputTimes.size() ||
            t < m_settings.outputTimes[m_nextOutput])
            return;
        ConvergenceSample s = sample(m_settings.outputTimes[m_nextOutput]);
        s.convergence += m.redistribution.rhoPlaten * m.redistribution.shedLoad(shedTrial(d));
        m_report.samples.push_back(s);
        ++m_nextOutput;
    }

    void runEvent() {
        EventModels models;
        const bool predictOutputs =
            m_settings.event.predictOutputs &&
            m_settings.event.loadModel == LoadModelKind::LearnedRedistribution;
        const BondLoadModel& model = models.active(m_settings.event.loadModel);
        refill(models);
        // One integrator for the whole run: bond slots never move during a run.
        DiameterIntegrator integrator(m_law, models.bonds, model, m_settings.event.integrator);
        integrator.reinit(m_sim.time(), CorrodingBonds::diametersOf(*m_sim.bonds()),
                          triggerFraction(models));
        double advanceSeconds = 0.0, refillSeconds = 0.0;
        const auto finish = [&] {
            m_report.integrator = integrator.stats();
            logger()->info(
                "clock: {:.3f} s advancing the diameters, {:.3f} s refilling the load "
                "model",
                advanceSeconds, refillSeconds);
            if (m_settings.event.loadModel == LoadModelKind::LearnedRedistribution)
                logger()->info("clock: redistribution learned over {} windows ({} discarded)",
                               models.windowsLearned, models.windowsDiscarded);
        };
        for (;;) {
            // Nothing corroding: ask for +inf, so that the integrator reports Quiescent (or the
            // failures pending at the current time) without ever constructing a CVODE session.
            const double target = integrator.corrodingCount() == 0 ? kInf : nextTarget();
            const auto advanceStart = std::chrono::steady_clock::now();
            const AdvanceResult res = integrator.advance(target);
            advanceSeconds += secondsSince(advanceStart);
            ++m_report.steps;
            if (res.status == AdvanceStatus::Quiescent) {
                finishQuiescent("quiescent: no bond corrodes");
                break;
            }
            writeDiameters(integrator.diameters());
            m_sim.setTime(res.time);
            switch (res.status) {
                case AdvanceStatus::Failure:
                    for (const CorrosionFailure& f : res.failures) {
                        if (!m_sim.bonds()->isActive(f.bond)) continue;
                        m_sim.breakBond(f.bond, f.cause());
                        logger()->debug(
                            "clock: t = {} s: bond {} failed ({}), D = {} m, "
                            "sigma = {} Pa, tau = {} Pa",
                            f.time, f.bond, engine::toString(f.cause()), f.diameter, f.sigma,
                            f.tau);
                    }
                    // An imploded bond had at most lambda_imp^2 of its stiffness left (1e-4 for
                    // psc.fis' 0.01), so removing it moves nothing measurable: keep integrating
                    // with the frozen loads (the integrator already switched it off) and let the
                    // next trigger or output time relax.
                    if (!m_settings.event.relaxAfterImplosion &&
                        std::all_of(res.failures.begin(), res.failures.end(),
                                    [](const CorrosionFailure& f) {
                                        return f.limit == FailureLimit::Implosion;
                                    }))
                        continue;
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
            if (res.status == AdvanceStatus::StopTime && predictOutputs &&
                res.time < m_settings.endTime) {
                // No relaxation: the platen is still at the last equilibrium; add the learned
                // response to the load shed since then, and keep integrating (no reinit).
                recordPredicted(res.time, models, integrator.diameters());
                continue;
            }
            if (!relax()) {
                finish();
                return;
            }
            if (res.status == AdvanceStatus::StopTime) {
                recordIfOutput(res.time);
                if (res.time >= m_settings.endTime) {
                    m_report.completed = true;
                    m_report.message = "reached endTime";
                    break;
                }
            }
            const auto refillStart = std::chrono::steady_clock::now();
            refill(models);
            integrator.reinit(m_sim.time(), CorrodingBonds::diametersOf(*m_sim.bonds()),
                              triggerFraction(models));
            refillSeconds += secondsSince(refillStart);
        }
        finish();
    }

    void writeDiameters(std::span<const double> d) {
        const engine::BondStore& bs = *m_sim.bonds();
        for (std::size_t i = 0; i < d.size(); ++i) {
            const auto b = static_cast<engine::BondIndex>(i);
            if (bs.isActive(b) && 0.5 * d[i] != bs.radius[i]) m_sim.setBondRadius(b, 0.5 * d[i]);
        }
    }

    // ---- stepped clock (physics.md 5.2, psc.fis) ----

    void runStepped() {
        const SteppedClockSettings& st = m_settings.stepped;
        engine::RelaxSettings stepRelax = m_settings.relax;
        if (st.relaxBlock > 0) {  // psc.fis: cycle a block, then test the ratio
            stepRelax.checkInterval = st.relaxBlock;
            stepRelax.minCycles = st.relaxBlock;
        }
        std::vector<double> sigma, radius;
        std::vector<std::uint8_t> intact;
        FrozenLoad loads;
        // psc.fis: the automatic step is estimated after every break; the first step has no
        // earlier estimate, so it is estimated at the load-application equilibrium too.
        bool needEstimate = true;
        double dtBase = st.fixedStep;
        long substeps = 0;  // since the last estimate
        double t = m_sim.time();
        for (;;) {
            const engine::BondStore& bs = *m_sim.bonds();
            const std::size_t n = bs.size();
            sigma.assign(n, 0.0);
            intact.assign(n, 0);
            bool anyCorroding = false;
            for (std::size_t i = 0; i < n; ++i) {
                const auto b = static_cast<engine::BondIndex>(i);
                if (!bs.isActive(b)) continue;
                intact[i] = 1;
                sigma[i] = m_sim.bondStress(b).sigma;
                anyCorroding = anyCorroding || m_law.isActive(sigma[i]);
            }
            if (!anyCorroding) {
                finishQuiescent("quiescent: no bond has sigma >= sigma_a");
                return;
            }
            if (t >= m_settings.endTime) {
                m_report.completed = true;
                m_report.message = "reached endTime";
                return;
            }
            if (st.automatic) {
                if (needEstimate) {
                    loads.resize(n);
                    for (std::size_t i = 0; i < n; ++i) {
                        const auto b = static_cast<engine::BondIndex>(i);
                        const engine::pbond::Deformation d =
                            intact[i] ? m_sim.bondDeformation(b)
                                      : engine::pbond::Deformation{0, 0, 0, 0};
                        loads.assignFromDeformation(i, d, bs.radius[i], bs.knBar[i], bs.ksBar[i]);
                    }
                    dtBase = pscAutomaticStep(m_law, bs.radius, bs.radius0, bs.sigmaC, bs.tauC,
                                              intact, loads, st.autoFraction);
                    // Guards: +inf (nothing would fail) -> go to the next target; 0 (a limit
                    // met within rounding) -> a tiny step, the relaxation breaks the bond.
                    if (!std::isfinite(dtBase)) dtBase = m_settings.endTime;
                    if (!(dtBase > 0.0)) dtBase = 1e-12 * m_settings.endTime;
                    substeps = 0;
                    needEstimate = false;
                } else if (substeps > 0 && substeps % st.doublingInterval == 0) {
                    dtBase *= 2.0;
                }
            }
            // Hit output times (and endTime) exactly; clipping does not touch dtBase.
            const double target = nextTarget();
            const double dt = std::min(dtBase, target - t);
            const bool clipped = dt >= target - t;
            const std::size_t failuresBefore = m_sim.failures().size();

            radius = bs.radius;
            const CorrosionStepOutcome out =
                stepCorrosion(m_law, dt, radius, bs.radius0, sigma, bs.sigmaC, intact);
            ++m_report.steps;
            ++substeps;
            for (std::size_t i = 0; i < n; ++i)
                // Imploded bonds (radius clamped at 0) are broken below, not resized.
                if (intact[i] && radius[i] > 0.0 && radius[i] != bs.radius[i])
                    m_sim.setBondRadius(static_cast<engine::BondIndex>(i), radius[i]);
            t = clipped ? target : t + dt;
            m_sim.setTime(t);
            for (const engine::BondIndex b : out.imploded)
                if (m_sim.bonds()->isActive(b)) {
                    m_sim.breakBond(b, engine::FailureCause::Implosion);
                    logger()->debug("clock: t = {} s: bond {} imploded", t, b);
                }
            // Corrosion failures: strength met at the new radius before any motion.
            for (std::size_t i = 0; i < n; ++i) {
                const auto b = static_cast<engine::BondIndex>(i);
                if (!m_sim.bonds()->isActive(b)) continue;
                const engine::pbond::Stress s = m_sim.bondStress(b);
                if (s.sigma >= bs.sigmaC[i] || s.tau >= bs.tauC[i]) {
                    m_sim.breakBond(b, engine::FailureCause::StressCorrosion);
                    logger()->debug("clock: t = {} s: bond {} failed by stress corrosion", t, b);
                }
            }
            if (!relax(stepRelax)) return;
            if (m_sim.failures().size() != failuresBefore) needEstimate = true;
            if (clipped) recordIfOutput(t);
        }
    }

    engine::Simulation& m_sim;
    const CorrosionLaw& m_law;
    const ClockSettings& m_settings;
    std::size_t m_servoWall;
    engine::Vec3 m_platen0 = engine::Vec3::Zero();
    engine::Vec3 m_normal = engine::Vec3::UnitZ();
    std::size_t m_failuresBefore = 0;
    std::size_t m_failuresAfterLoad = 0;
    std::size_t m_nextOutput = 0;
    ClockReport m_report;
};

}  // namespace

ClockReport runClock(engine::Simulation& sim, const CorrosionLaw& law,
                     const ClockSettings& settings) {
    law.validate();
    settings.validate();
    if (sim.bonds() == nullptr || sim.bonds()->size() == 0)
        throw engine::ParameterError("clock: the simulation has no bonds");
    if (!sim.hasServo()) throw engine::ParameterError("clock: the simulation has no servo platen");
    return ClockRun(sim, law, settings).run();
}

}  // namespace agedem::corrosion
