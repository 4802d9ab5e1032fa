// Checkpoints of the clocks (docs/checkpoints.md, "Clock state"): the clean points of both
// loops, the loop state a checkpoint holds (ClockResumeState) and its binary record, and the
// event clock's load models in that record.
#include "ClockCommon.hpp"

#include <agedem/engine/BinaryIo.hpp>

#include <sstream>

namespace agedem::corrosion {

namespace {

constexpr std::uint64_t kMagic = 0x4b434f4c434d4741ull;  // "AGMCLOCK" read little-endian
constexpr std::uint64_t kVersion = 4;
constexpr std::uint64_t kModelsTag = 0x534c45444f4dull;  // "MODELS"
constexpr std::uint64_t kEndTag = 0x444e45ull;           // "END"

using engine::BinaryReader;
using engine::BinaryWriter;

void writeFrozen(BinaryWriter& w, const FrozenDeformation& f) {
    w.vector(f.knBar);
    w.vector(f.ksBar);
    w.vector(f.un);
    w.vector(f.us);
    w.vector(f.twist);
    w.vector(f.bend);
}
FrozenDeformation readFrozen(BinaryReader& r) {
    FrozenDeformation f;
    f.knBar = r.vector<double>();
    f.ksBar = r.vector<double>();
    f.un = r.vector<double>();
    f.us = r.vector<double>();
    f.twist = r.vector<double>();
    f.bend = r.vector<double>();
    return f;
}

void writeReport(BinaryWriter& w, const ClockReport& rep) {
    w.u64(rep.samples.size());
    for (const ConvergenceSample& s : rep.samples) {
        w.f64(s.time);
        w.f64(s.convergence);
        w.f64(s.platenForce);
        w.u64(s.failures);
        w.u64(s.activeBonds);
        w.u64(s.platenContacts);
        for (const std::size_t n : s.failuresByCause) w.u64(n);
    }
    w.u64(rep.relaxations);
    w.i64(rep.relaxCycles);
    w.u64(rep.failures);
    w.u64(rep.loadApplicationFailures);
    w.f64(rep.worstServoError);
    w.f64(rep.wallSeconds);
    w.f64(rep.loadApplicationSeconds);
    w.f64(rep.relaxSeconds);
    w.f64(rep.corrosionSeconds);
    w.i64(rep.steps);
    w.u64(rep.relaxationsAfterFailure);
    w.u64(rep.relaxationsAtTrigger);
    w.u64(rep.relaxationsAtOutput);
    w.i64(rep.integrator.steps);
    w.i64(rep.integrator.rhsEvals);
    w.i64(rep.integrator.rootEvals);
    w.i64(rep.integrator.reinits);
    w.i64(rep.integrator.sessions);
    w.boolean(rep.completed);
    w.text(rep.message);
}
ClockReport readReport(BinaryReader& r) {
    ClockReport rep;
    const std::uint64_t n = r.u64();
    if (n > (std::uint64_t{1} << 32)) throw engine::ParameterError("checkpoint: malformed samples");
    for (std::uint64_t k = 0; k < n; ++k) {
        ConvergenceSample s;
        s.time = r.f64();
        s.convergence = r.f64();
        s.platenForce = r.f64();
        s.failures = r.u64();
        s.activeBonds = r.u64();
        s.platenContacts = r.u64();
        for (std::size_t& c : s.failuresByCause) c = r.u64();
        rep.samples.push_back(s);
    }
    rep.relaxations = r.u64();
    rep.relaxCycles = r.i64();
    rep.failures = r.u64();
    rep.loadApplicationFailures = r.u64();
    rep.worstServoError = r.f64();
    rep.wallSeconds = r.f64();
    rep.loadApplicationSeconds = r.f64();
    rep.relaxSeconds = r.f64();
    rep.corrosionSeconds = r.f64();
    rep.steps = r.i64();
    rep.relaxationsAfterFailure = r.u64();
    rep.relaxationsAtTrigger = r.u64();
    rep.relaxationsAtOutput = r.u64();
    rep.integrator.steps = r.i64();
    rep.integrator.rhsEvals = r.i64();
    rep.integrator.rootEvals = r.i64();
    rep.integrator.reinits = r.i64();
    rep.integrator.sessions = r.i64();
    rep.completed = r.boolean();
    rep.message = r.text();
    return rep;
}

}  // namespace

// ---- the learned redistribution's window ------------------------------------------------------

void RedistributionLearner::save(BinaryWriter& w) const {
    w.f64(minWindowFraction);
    w.f64(trendGain);
    w.f64(maxTrend);
    writeFrozen(w, m_frozen);
    w.vector(m_d);
    w.vector(m_weight);
    w.f64(m_platen);
    w.vector(m_prevSecantSigma);
    w.vector(m_prevSecantTau);
    w.f64(m_lastShed);
}

void RedistributionLearner::load(BinaryReader& r) {
    minWindowFraction = r.f64();
    trendGain = r.f64();
    maxTrend = r.f64();
    m_frozen = readFrozen(r);
    m_d = r.vector<double>();
    m_weight = r.vector<double>();
    m_platen = r.f64();
    m_prevSecantSigma = r.vector<double>();
    m_prevSecantTau = r.vector<double>();
    m_lastShed = r.f64();
}

// ---- the clock's loop state --------------------------------------------------------------------

void ClockResumeState::save(std::ostream& os) const {
    BinaryWriter w(os);
    w.u64(kMagic);
    w.u64(kVersion);
    w.item(kind);
    w.f64(time);
    writeReport(w, report);
    w.u64(cleanPoints);
    w.f64(endTime);
    w.vector(outputTimes);
    w.vec3(platen0);
    w.vec3(normal);
    w.u64(failuresBefore);
    w.u64(failuresAfterLoad);
    w.u64(nextOutput);
    w.boolean(needEstimate);
    w.f64(dtBase);
    w.i64(substeps);
    w.text(eventModels);
    w.u64(kEndTag);
    if (!w.good()) throw engine::ParameterError("checkpoint: the clock state could not be written");
}

ClockResumeState ClockResumeState::load(std::istream& is) {
    BinaryReader r(is);
    if (r.u64() != kMagic) throw engine::ParameterError("checkpoint: not an agedem clock state");
    const std::uint64_t version = r.u64();
    if (version != kVersion)
        throw engine::ParameterError("checkpoint: clock state version " + std::to_string(version) +
                                     " (this agedem reads version " + std::to_string(kVersion) +
                                     ")");
    ClockResumeState s;
    const std::uint64_t kind = r.u64();
    if (kind > static_cast<std::uint64_t>(ClockKind::Event))
        throw engine::ParameterError("checkpoint: malformed clock kind");
    s.kind = static_cast<ClockKind>(kind);
    s.time = r.f64();
    s.report = readReport(r);
    s.cleanPoints = r.u64();
    s.endTime = r.f64();
    s.outputTimes = r.vector<double>();
    s.platen0 = r.vec3();
    s.normal = r.vec3();
    s.failuresBefore = r.u64();
    s.failuresAfterLoad = r.u64();
    s.nextOutput = r.u64();
    s.needEstimate = r.boolean();
    s.dtBase = r.f64();
    s.substeps = r.i64();
    s.eventModels = r.text();
    r.expect(kEndTag, "clock state (end marker)");
    if (s.nextOutput > s.outputTimes.size())
        throw engine::ParameterError("checkpoint: malformed output cursor");
    return s;
}

namespace detail {

// ---- the event clock's load models -------------------------------------------------------------

std::string EventModels::save() const {
    std::ostringstream os;
    BinaryWriter w(os);
    w.u64(kModelsTag);
    w.vector(bonds.diameter0);
    w.vector(bonds.sigmaC);
    w.vector(bonds.tauC);
    w.vector(bonds.intact);
    w.vector(bonds.watch);
    writeFrozen(w, frozenDeformation);
    w.vector(frozenLoad.fn);
    w.vector(frozenLoad.fs);
    w.vector(frozenLoad.mt);
    w.vector(frozenLoad.mb);
    const LearnedRedistribution& lr = redistribution;
    writeFrozen(w, lr.frozen);
    w.vector(lr.diameter);
    w.vector(lr.shedWeight);
    w.vector(lr.rhoSigma);
    w.vector(lr.rhoTau);
    w.f64(lr.rhoPlaten);
    learner.save(w);
    w.u64(windowFailureIndex);
    w.u64(windowsLearned);
    w.u64(windowsDiscarded);
    w.boolean(hasLearned);
    w.u64(kEndTag);
    return os.str();
}

void EventModels::load(const std::string& record) {
    std::istringstream is(record);
    BinaryReader r(is);
    r.expect(kModelsTag, "event clock models");
    bonds.diameter0 = r.vector<double>();
    bonds.sigmaC = r.vector<double>();
    bonds.tauC = r.vector<double>();
    bonds.intact = r.vector<std::uint8_t>();
    bonds.watch = r.vector<std::uint8_t>();
    frozenDeformation = readFrozen(r);
    frozenLoad.fn = r.vector<double>();
    frozenLoad.fs = r.vector<double>();
    frozenLoad.mt = r.vector<double>();
    frozenLoad.mb = r.vector<double>();
    LearnedRedistribution& lr = redistribution;
    lr.frozen = readFrozen(r);
    lr.diameter = r.vector<double>();
    lr.shedWeight = r.vector<double>();
    lr.rhoSigma = r.vector<double>();
    lr.rhoTau = r.vector<double>();
    lr.rhoPlaten = r.f64();
    learner.load(r);
    windowFailureIndex = r.u64();
    windowsLearned = r.u64();
    windowsDiscarded = r.u64();
    hasLearned = r.boolean();
    r.expect(kEndTag, "event clock models (end marker)");
    // Derived from the weights and diameters just read, as refill() left it.
    lr.indexContributors();
}

// ---- clean points ------------------------------------------------------------------------------

double ClockRun::wallSeconds() const {
    return m_wallBefore + secondsSince(m_start);
}

ClockResumeState ClockRun::snapshot() const {
    ClockResumeState s;
    s.kind = settings.kind;
    s.time = sim.time();
    s.report = report;
    s.report.wallSeconds = wallSeconds();
    s.cleanPoints = m_cleanPoints;
    s.endTime = settings.endTime;
    s.outputTimes = settings.outputTimes;
    s.platen0 = m_platen0;
    s.normal = m_normal;
    s.failuresBefore = m_failuresBefore;
    s.failuresAfterLoad = m_failuresAfterLoad;
    s.nextOutput = m_nextOutput;
    return s;
}

void ClockRun::restore(const ClockResumeState& s) {
    report = s.report;
    m_wallBefore = s.report.wallSeconds;
    m_cleanPoints = s.cleanPoints;
    m_platen0 = s.platen0;
    report.platenAtLoad = s.platen0;  // kept as platen0, not in the report's own record
    m_normal = s.normal;
    m_failuresBefore = s.failuresBefore;
    m_failuresAfterLoad = s.failuresAfterLoad;
    m_nextOutput = s.nextOutput;
    m_atResumePoint = true;
    // A clean point lies right after an accepted equilibrium: the restored state is it.
    m_lastEquilibrium = sample(sim.time());
}

bool ClockRun::checkpointDue() const {
    const ClockSettings::Checkpoints& cp = settings.checkpoint;
    if (cp.everyCleanPoints > 0)
        return m_cleanPoints % static_cast<std::size_t>(cp.everyCleanPoints) == 0;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_lastCheckpoint)
               .count() >= cp.wallInterval;
}

bool ClockRun::cleanPoint(const std::function<void(ClockResumeState&)>& fill) {
    if (settings.progress) {
        ClockProgress p;
        p.time = sim.time();
        p.endTime = settings.endTime;
        p.failures = sim.failures().size() - m_failuresAfterLoad;
        p.convergence = convergenceNow();
        p.stopConvergence = settings.stopConvergence;
        p.samples = report.samples.size();
        p.wallSeconds = wallSeconds();
        p.checkpoints = m_checkpointsWritten;
        settings.progress(p);
    }
    const bool pause = settings.pauseAfterSample > 0.0 && !report.samples.empty() &&
                       report.samples.back().time >= settings.pauseAfterSample;
    // The first clean point of a resumed run is the one its checkpoint was taken at: nothing
    // to write, and a pause there leaves that checkpoint as it is.
    if (m_atResumePoint) {
        m_atResumePoint = false;
    } else {
        ++m_cleanPoints;
        if (settings.checkpoint.write && (pause || checkpointDue())) {
            ClockResumeState s = snapshot();
            fill(s);
            settings.checkpoint.write(sim, s);
            ++m_checkpointsWritten;
            m_lastCheckpoint = std::chrono::steady_clock::now();
        }
    }
    if (pause) {
        report.paused = true;
        report.message = "paused at t = " + str(sim.time()) + " s, after the sample at " +
                         str(report.samples.back().time) + " s";
    }
    return pause;
}

}  // namespace detail

}  // namespace agedem::corrosion
