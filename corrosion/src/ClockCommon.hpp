#pragma once
// Private to agedem_corrosion: the parts of one runClock() call and the state they share.
//
//   Clock.cpp            runClock: checks, load application at t = 0, dispatch, the report
//   ClockCommon.cpp      settings validation; samples, output times, the relaxation wrapper
//   LoadModelUpkeep.cpp  the event clock's load models, refilled and learned at each equilibrium
//   EventClock.cpp       the event loop (docs/physics.md, "Event clock")
//   SteppedClock.cpp     the PSC stepped loop (docs/physics.md, "PSC step control")

#include <agedem/corrosion/BondLoadModel.hpp>
#include <agedem/corrosion/Clock.hpp>
#include <agedem/corrosion/CorrosionLaw.hpp>
#include <agedem/corrosion/LoadRedistribution.hpp>
#include <agedem/engine/Simulation.hpp>

#include <chrono>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace agedem::corrosion::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// s of wall-clock time since start.
double secondsSince(std::chrono::steady_clock::time_point start);

/// v as an ostream prints it (for messages).
std::string str(double v);

/// One run of either clock: the simulation, the report being filled, the platen reference and
/// the output-time cursor. Both loops record samples and relax only through it, so that the
/// report's bookkeeping is the same for both.
class ClockRun {
  public:
    ClockRun(engine::Simulation& sim, const CorrosionLaw& law, const ClockSettings& settings,
             const ClockResumeState* resume = nullptr);

    /// Load application, then the clock selected by settings.kind; returns the report.
    ClockReport run();

    engine::Simulation& sim;
    const CorrosionLaw& law;
    const ClockSettings& settings;
    ClockReport report;
    /// Set when the run continues from a checkpoint (resumeClock): the loops take their state
    /// from it instead of starting afresh.
    const ClockResumeState* resume = nullptr;

    /// A clean point of the loop (ClockCheckpoint.cpp): reports progress and, when one is due,
    /// writes a checkpoint with the common state plus what `fill` adds (the loop's own). True
    /// when the run pauses here (ClockSettings::pauseAfterSample; the report says so): the loop
    /// then ends.
    [[nodiscard]] bool cleanPoint(const std::function<void(ClockResumeState&)>& fill);
    /// m: servo platen displacement along its normal since the t = 0 equilibrium.
    double convergenceNow() const;
    /// The sample at time t (s) of the current state.
    ConvergenceSample sample(double t) const;

    /// Relaxes after an event/step with settings.relax (or the given criterion), counting it in
    /// the report; false (and the engine's message in the report) if it did not converge, or
    /// when the equilibrium passed settings.stopConvergence (the report then says completed and
    /// stoppedAtConvergence). Either way the loop ends.
    bool relax();
    bool relax(const engine::RelaxSettings& criterion);

    /// The next output time, or endTime once every output is written (s).
    double nextTarget() const;
    /// True if t (s) has reached the next output time that has no sample yet.
    bool outputDue(double t) const;
    /// Appends s as the next output time's sample (call only when outputDue).
    void recordOutput(const ConvergenceSample& s);
    /// Records the current state as the output sample if t is the next output time.
    void recordIfOutput(double t);
    /// Nothing corrodes any more: the state is final; write every remaining sample.
    void finishQuiescent(const char* why);
    /// The run cannot go on from here (a relaxation or the diameters' integration failed): the
    /// report says why, and the last accepted equilibrium is the curve's last sample
    /// (docs/physics.md, "When a run fails").
    void endWithoutEquilibrium(const std::string& why);

  private:
    /// Load application at t = 0, then the loop.
    void runFromStart();
    /// The common part of a checkpoint (ClockCheckpoint.cpp) and its inverse.
    ClockResumeState snapshot() const;
    /// A periodic checkpoint is due at this clean point (ClockSettings::Checkpoints).
    bool checkpointDue() const;
    void restore(const ClockResumeState& s);
    double wallSeconds() const;

    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point m_lastCheckpoint = m_start;
    double m_wallBefore = 0.0;  // s of wall time before a resume
    std::size_t m_cleanPoints = 0;
    std::size_t m_checkpointsWritten = 0;
    bool m_atResumePoint = false;  // the next clean point is the one resumed from
    std::size_t m_servoWall;
    engine::Vec3 m_platen0 = engine::Vec3::Zero();
    engine::Vec3 m_normal = engine::Vec3::UnitZ();
    std::size_t m_failuresBefore = 0;
    std::size_t m_failuresAfterLoad = 0;
    std::size_t m_nextOutput = 0;
    /// The state at the last accepted equilibrium after t = 0: a run whose next relaxation
    /// fails ends with it as its last sample (docs/physics.md, "When a run fails").
    std::optional<ConvergenceSample> m_lastEquilibrium;
};

/// The event clock's three load models and what they learn; one of them is used
/// (settings.event.loadModel). LoadModelUpkeep.cpp.
struct EventModels {
    CorrodingBonds bonds;
    FrozenDeformation frozenDeformation;
    FrozenLoad frozenLoad;
    LearnedRedistribution redistribution;
    RedistributionLearner learner;
    std::size_t windowFailureIndex = 0;  // sim.failures() index where the window began
    std::size_t windowsLearned = 0;
    std::size_t windowsDiscarded = 0;
    bool hasLearned = false;  // rho holds a learned window (not the 0 fallback)

    const BondLoadModel& active(LoadModelKind kind) const;

    /// Fills the static data and the active load model from the current equilibrium of run.sim
    /// (for the learned model: learns from the window that ends here, then starts the next).
    void refill(const ClockRun& run);

    /// The models as a checkpoint holds them (ClockCheckpoint.cpp).
    std::string save() const;
    void load(const std::string& record);

    /// Trigger fraction for the next interval: eps x learningFraction while the learned model
    /// has nothing learned, otherwise -1 (the integrator's own eps).
    double triggerFraction(const EventClockSettings& ev) const;

  private:
    void logModelError(const ClockRun& run, std::span<const engine::pbond::Stress> actual,
                       std::span<const double> d) const;
    void markWatched(const ClockRun& run, std::span<const engine::pbond::Stress> actual);
};

/// Diameters for LearnedRedistribution::shedLoad: bonds broken since the equilibrium -> 0.
std::vector<double> shedTrial(const engine::BondStore& bonds, std::span<const double> d);

/// The event loop (EventClock.cpp).
void runEventClock(ClockRun& run);
/// The PSC stepped loop (SteppedClock.cpp).
void runSteppedClock(ClockRun& run);

}  // namespace agedem::corrosion::detail
