// runClock: the checks, the load application at t = 0 that both clocks share, the dispatch to
// the event loop (EventClock.cpp) or the stepped loop (SteppedClock.cpp), and the report.
#include "ClockCommon.hpp"

#include <agedem/corrosion/CvodeSession.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <utility>

namespace agedem::corrosion {

namespace detail {

ClockReport ClockRun::run() {
    if (resume) {
        // A resumed run: the load application and the loop up to the clean point are in the
        // restored state (ClockCheckpoint.cpp).
        restore(*resume);
        if (settings.kind == ClockKind::Event)
            runEventClock(*this);
        else
            runSteppedClock(*this);
    } else {
        runFromStart();
    }
    report.failures = sim.failures().size() - m_failuresBefore;
    report.wallSeconds = wallSeconds();
    report.corrosionSeconds =
        std::max(0.0, report.wallSeconds - report.loadApplicationSeconds - report.relaxSeconds);
    logger()->info(
        "clock ({}): {} at t = {} s: {} failures, {} relaxations ({} cycles), "
        "{} steps, worst servo error {:.3g}, {:.2f} s ({:.2f} s relaxing, {:.2f} s corroding)",
        settings.kind == ClockKind::Event ? "event" : "stepped",
        report.completed ? "completed" : "stopped", sim.time(), report.failures, report.relaxations,
        report.relaxCycles, report.steps, report.worstServoError, report.wallSeconds,
        report.relaxSeconds, report.corrosionSeconds);
    return std::move(report);
}

void ClockRun::runFromStart() {
    sim.setTime(0.0);
    const std::size_t before = sim.failures().size();
    // Load application (t = 0): immediate failures are mechanical.
    const engine::RelaxResult r0 = sim.relax(settings.relax);
    report.loadApplicationFailures = sim.failures().size() - before;
    report.loadApplicationSeconds = secondsSince(m_start);
    m_failuresBefore = before;
    m_failuresAfterLoad = sim.failures().size();
    if (!r0.converged) {
        report.message = "load application: " + r0.message;
    } else {
        report.worstServoError = sim.servoError();
        m_platen0 = sim.wall(m_servoWall).point;
        m_normal = sim.wall(m_servoWall).normal.normalized();
        report.platenAtLoad = m_platen0;
        report.samples.push_back(sample(0.0));
        if (settings.sampleObserver) settings.sampleObserver(sim, report.samples.back());
        if (settings.kind == ClockKind::Event)
            runEventClock(*this);
        else
            runSteppedClock(*this);
    }
}

}  // namespace detail

ClockReport runClock(engine::Simulation& sim, const CorrosionLaw& law,
                     const ClockSettings& settings) {
    law.validate();
    settings.validate();
    if (sim.bonds() == nullptr || sim.bonds()->size() == 0)
        throw engine::ParameterError("clock: the simulation has no bonds");
    if (!sim.hasServo()) throw engine::ParameterError("clock: the simulation has no servo platen");
    return detail::ClockRun(sim, law, settings).run();
}

ClockReport resumeClock(engine::Simulation& sim, const CorrosionLaw& law,
                        const ClockSettings& settings, const ClockResumeState& state) {
    law.validate();
    settings.validate();
    if (sim.bonds() == nullptr || sim.bonds()->size() == 0)
        throw engine::ParameterError("clock: the simulation has no bonds");
    if (!sim.hasServo()) throw engine::ParameterError("clock: the simulation has no servo platen");
    if (state.kind != settings.kind || state.endTime != settings.endTime ||
        state.outputTimes != settings.outputTimes)
        throw engine::ParameterError(
            "checkpoint: the clock settings (kind, endTime, outputTimes) differ from the run "
            "that wrote it");
    if (state.time != sim.time())
        throw engine::ParameterError(
            "checkpoint: the simulation was not saved with this clock state (times differ)");
    return detail::ClockRun(sim, law, settings, &state).run();
}

}  // namespace agedem::corrosion
