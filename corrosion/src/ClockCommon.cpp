// Bookkeeping both clocks share: settings validation, samples at output times, the relaxation
// wrapper that counts relaxations and their cost in the report.
#include "ClockCommon.hpp"

#include <agedem/corrosion/CvodeSession.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace agedem::corrosion {

namespace {

[[noreturn]] void fail(const std::string& key, const std::string& what) {
    throw engine::ParameterError("clock." + key + ": " + what);
}

}  // namespace

void ClockSettings::validate() const {
    using detail::str;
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
    if (!(stopConvergence >= 0.0))
        fail("stopConvergence", "must be >= 0 m (0 = never), got " + str(stopConvergence));
    if (!(pauseAfterSample >= 0.0) || !std::isfinite(pauseAfterSample))
        fail("pauseAfterSample",
             "must be a finite time >= 0 s (0 = never), got " + str(pauseAfterSample));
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
            fail("stepped.relaxBlock",
                 "must be in [0, relax.maxCycles = " + std::to_string(relax.maxCycles) + "], got " +
                     std::to_string(stepped.relaxBlock));
    } else {
        try {
            event.integrator.validate();
        } catch (const engine::ParameterError& e) {
            fail("event.integrator", e.what());
        }
        if (!(event.learningFraction > 0.0 && event.learningFraction <= 1.0))
            fail("event.learningFraction", "must be in (0, 1], got " + str(event.learningFraction));
        if (!(event.failureWindow >= 0.0 && event.failureWindow < 1.0))
            fail("event.failureWindow", "must be in [0, 1), got " + str(event.failureWindow));
    }
}

namespace detail {

double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string str(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

ClockRun::ClockRun(engine::Simulation& sim_, const CorrosionLaw& law_,
                   const ClockSettings& settings_, const ClockResumeState* resume_)
    : sim(sim_), law(law_), settings(settings_), resume(resume_), m_servoWall(sim_.servo().wall) {}

double ClockRun::convergenceNow() const {
    return (sim.wall(m_servoWall).point - m_platen0).dot(m_normal);
}

ConvergenceSample ClockRun::sample(double t) const {
    ConvergenceSample s;
    s.time = t;
    s.convergence = convergenceNow();
    s.platenForce = sim.wallForce(m_servoWall);
    s.platenContacts = sim.wallContactCount(m_servoWall);
    s.failures = sim.failures().size() - m_failuresAfterLoad;
    for (std::size_t k = m_failuresAfterLoad; k < sim.failures().size(); ++k)
        ++s.failuresByCause[static_cast<std::size_t>(sim.failures()[k].cause)];
    const engine::BondStore& bs = *sim.bonds();
    for (std::size_t b = 0; b < bs.size(); ++b)
        if (bs.isActive(static_cast<engine::BondIndex>(b))) ++s.activeBonds;
    return s;
}

bool ClockRun::relax() {
    return relax(settings.relax);
}

bool ClockRun::relax(const engine::RelaxSettings& criterion) {
    const auto start = std::chrono::steady_clock::now();
    const engine::RelaxResult r = sim.relax(criterion);
    report.relaxSeconds += secondsSince(start);
    ++report.relaxations;
    report.relaxCycles += r.cycles;
    if (!r.converged) {
        endWithoutEquilibrium("relaxation at t = " + str(sim.time()) + " s: " + r.message);
        return false;
    }
    report.worstServoError = std::max(report.worstServoError, sim.servoError());
    m_lastEquilibrium = sample(sim.time());
    if (settings.stopConvergence > 0.0 && convergenceNow() > settings.stopConvergence) {
        // The run has gone past what its caller asked for: end it here, at an equilibrium,
        // with that equilibrium as the last sample (docs/calibration.md, "Stopping a trial").
        report.samples.push_back(*m_lastEquilibrium);
        if (settings.sampleObserver) settings.sampleObserver(sim, report.samples.back());
        report.completed = true;
        report.stoppedAtConvergence = true;
        report.message = "stopped at t = " + str(sim.time()) + " s: convergence " +
                         str(convergenceNow()) + " m passed the stop at " +
                         str(settings.stopConvergence) + " m";
        return false;
    }
    return true;
}

double ClockRun::nextTarget() const {
    return m_nextOutput < settings.outputTimes.size() ? settings.outputTimes[m_nextOutput]
                                                      : settings.endTime;
}

bool ClockRun::outputDue(double t) const {
    return m_nextOutput < settings.outputTimes.size() && t >= settings.outputTimes[m_nextOutput];
}

void ClockRun::recordOutput(const ConvergenceSample& s) {
    report.samples.push_back(s);
    ++m_nextOutput;
    if (settings.sampleObserver) settings.sampleObserver(sim, s);
}

void ClockRun::recordIfOutput(double t) {
    if (outputDue(t)) recordOutput(sample(settings.outputTimes[m_nextOutput]));
}

void ClockRun::endWithoutEquilibrium(const std::string& why) {
    report.message = why;
    logger()->warn("clock: {}", report.message);
    // The run ends without an equilibrium here, but its last one is still a point of the
    // curve: without it the curve would end at the last output time, up to an output
    // interval earlier.
    if (m_lastEquilibrium &&
        (report.samples.empty() || m_lastEquilibrium->time > report.samples.back().time))
        report.samples.push_back(*m_lastEquilibrium);
}

void ClockRun::finishQuiescent(const char* why) {
    for (; m_nextOutput < settings.outputTimes.size(); ++m_nextOutput) {
        report.samples.push_back(sample(settings.outputTimes[m_nextOutput]));
        if (settings.sampleObserver) settings.sampleObserver(sim, report.samples.back());
    }
    report.completed = true;
    report.message = why;
}

}  // namespace detail

}  // namespace agedem::corrosion
