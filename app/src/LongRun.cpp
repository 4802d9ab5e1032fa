// The progress line and the shared end of `run` and `resume` (LongRun.hpp).
#include "LongRun.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

namespace agedem::app {

namespace {

/// h m s for a duration in seconds ("1h02m", "3m05s", "12s").
std::string clockText(double s) {
    if (!(s >= 0.0) || s > 1e9) return "?";
    const long t = static_cast<long>(s + 0.5);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else if (t >= 60)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%lds", t);
    return buf;
}

}  // namespace

ProgressLine::ProgressLine() : m_tty(::isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() {
    finish();
}

void ProgressLine::update(const corrosion::ClockProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!m_firstTime) m_firstTime = p.time;
    const double interval = m_tty ? kTtyInterval : kLogInterval;
    if (m_last && std::chrono::duration<double>(now - *m_last).count() < interval) return;
    if (!m_last && !m_tty) {  // the first log line after one interval, not at t = 0
        m_last = now;
        return;
    }
    m_last = now;
    // ETA from the simulated-time progress of this process (a resumed run has its own rate).
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    const double done = p.time - *m_firstTime;
    const double eta = done > 0.0 ? elapsed * (p.endTime - p.time) / done : -1.0;
    char line[256];
    std::snprintf(line, sizeof line,
                  "t = %.3g d of %.3g d (%.1f %%), %zu failures, convergence %.4g nm, wall %s, "
                  "ETA %s",
                  p.time / 86400.0, p.endTime / 86400.0,
                  p.endTime > 0.0 ? 100.0 * p.time / p.endTime : 0.0, p.failures,
                  p.convergence * 1e9, clockText(p.wallSeconds).c_str(), clockText(eta).c_str());
    if (m_tty) {
        std::cerr << "\r\033[K" << line << std::flush;
        m_drawn = true;
    } else {
        std::cerr << "agedem: progress: " << line << "\n" << std::flush;
    }
}

void ProgressLine::finish() {
    if (m_tty && m_drawn) std::cerr << "\n" << std::flush;
    m_drawn = false;
}

scene::RunHooks longRunHooks(ProgressLine& progress) {
    scene::RunHooks hooks;
    hooks.progress = [&progress](const corrosion::ClockProgress& p) { progress.update(p); };
    if (const char* k = std::getenv("AGEDEM_KILL_AFTER_CHECKPOINTS")) {
        const long after = std::strtol(k, nullptr, 10);
        auto count = std::make_shared<long>(0);
        hooks.checkpointWritten = [after, count](const std::filesystem::path&) {
            if (++*count == after) std::raise(SIGKILL);
        };
    }
    return hooks;
}

int finishRun(const scene::ScenarioSpec& spec, const scene::RunResult& run) {
    scene::writeRunOutputs(spec, run, spec.output.dir);
    const auto& c = run.clock;
    if (c.completed) scene::removeCheckpoint(spec.output.dir);
    std::cout << "agedem: " << spec.name << ": " << run.build.particles << " particles, "
              << run.build.bonds << " bonds; " << run.failures.size() << " failures ("
              << c.loadApplicationFailures << " at load application); final convergence "
              << (c.samples.empty() ? 0.0 : c.samples.back().convergence)
              << " m at t = " << (c.samples.empty() ? 0.0 : c.samples.back().time) << " s; "
              << c.relaxations << " relaxations, clock " << c.wallSeconds
              << " s; worst servo error " << c.worstServoError << "\n  outputs in "
              << spec.output.dir.string() << "\n";
    if (!c.completed) {
        std::cerr << "agedem: run did not complete: " << c.message << "\n";
        return 1;
    }
    return 0;
}

}  // namespace agedem::app
