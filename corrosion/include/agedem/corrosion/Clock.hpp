#pragma once
/// The two clocks that drive a set-up Simulation through physical time (docs/physics.md,
/// "PSC step control" and "Event clock").
///
/// * Stepped (docs/physics.md, "PSC step control"; Itasca PSC psc.fis): relax, corrode every
///   active bond over dt at its equilibrium stress (stepCorrosion), t += dt, relax again; dt
///   fixed or PSC-automatic.
/// * Event (docs/physics.md, "Event clock"): between equilibria the corroding bond diameters are
///   integrated by one DiameterIntegrator (CVODE + root finding) under a load model (default:
///   the learned redistribution, LoadRedistribution.hpp); the clock jumps to the next failure or
///   re-equilibration trigger (eps), writes the diameters back, breaks the failed bonds,
///   relaxes, learns, refills the model and re-initialises the integrator. Implosion-only
///   events and (with the learned model) output times are handled without a relaxation.
///
/// Both clocks first relax at t = 0 (load application) and measure the convergence (servo platen
/// displacement along its normal) from that equilibrium. Units: SI (s, m, N, Pa).
///
/// Failure causes (docs/physics.md, "Failure causes"). Whoever breaks a bond at a strength limit
/// (the engine in a relaxation, the event clock at an integrator root, the stepped clock's
/// post-step check) labels it with engine::strengthFailureCause: Shear at the shear strength,
/// StressCorrosion at the tensile strength of a corroded bond, Tension at that of an intact-size
/// bond. Implosion (Rb < lambda_imp Rb0) is the clocks' own. So the same failure gets the same
/// label in both clocks, although the stepped clock finds most of them in the relaxation after
/// a step (with the total formulation a corrosion step never raises a bond's stress at frozen
/// geometry) and the event clock at the root.

#include <agedem/corrosion/CorrosionLaw.hpp>
#include <agedem/corrosion/DiameterIntegrator.hpp>
#include <agedem/corrosion/LoadRedistribution.hpp>
#include <agedem/engine/Simulation.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace agedem::corrosion {

struct ClockProgress;      // below: what the progress callback receives
struct ClockResumeState;   // below: the loop state a checkpoint holds
struct ConvergenceSample;  // below: one output sample

enum class ClockKind : std::uint8_t { Stepped, Event };
/// How bond stresses evolve between equilibria (BondLoadModel.hpp, LoadRedistribution.hpp).
enum class LoadModelKind : std::uint8_t { FrozenDeformation, FrozenLoad, LearnedRedistribution };

/// psc.fis relaxes in blocks of this many cycles (docs/physics.md, "PSC step control"); see
/// SteppedClockSettings::relaxBlock.
inline constexpr long kPscRelaxBlock = 500;

/// PSC stepped clock (docs/physics.md, "PSC step control").
struct SteppedClockSettings {
    bool automatic = true;   ///< PSC automatic step; false = fixed step
    double fixedStep = 0.0;  ///< s (> 0 when !automatic)
    double autoFraction =
        0.25;                  ///< dt = fraction x smallest estimated time to failure after a break
    int doublingInterval = 4;  ///< dt doubles every this many substeps without a break
    /// Relaxation after each step, in cycles per block. > 0: psc.fis' loop (docs/physics.md,
    /// "PSC step control"): cycle a block of this many, then test the ratio, repeat; at least one
    /// block per step (PSC: kPscRelaxBlock, the default, so that the stepped clock is the peer as
    /// it is).
    /// 0: agedem's relaxation (ClockSettings::relax as given, ratio tested every
    /// relax.checkInterval cycles, possibly 0 cycles), a stronger baseline than PSC. Load
    /// application (t = 0) always uses ClockSettings::relax, so all runs start alike.
    long relaxBlock = kPscRelaxBlock;
};

/// Event clock (docs/physics.md, "Event clock").
struct EventClockSettings {
    DiameterIntegratorSettings integrator;  ///< rtol, atol, eps (reequilibrationFraction)
    /// The learned redistribution by default; frozen deformation is the model-free limit (the
    /// compare reference), frozen load the dead-load bound.
    LoadModelKind loadModel = LoadModelKind::LearnedRedistribution;
    /// Relax after an event in which only implosions happened. Off by default: an imploded
    /// bond keeps at most lambda_imp^2 of its stiffness, so its removal is deferred to the next
    /// trigger or output relaxation.
    bool relaxAfterImplosion = false;
    /// Dimensionless, in [0, 1). > 0: a failure other than an implosion at time t opens a window
    /// to t (1 + failureWindow); the integration goes on through it (the failed bonds switched
    /// off, as after an implosion) and one relaxation at its end, or at an earlier trigger or
    /// output time, removes every bond that failed in it (docs/physics.md, "Event clock",
    /// "Failure windows"). Relative to t, so a run with k beta1 is still the same run on t / k.
    /// 0 (the default): relax at every failure.
    double failureWindow = 0.0;
    /// LearnedRedistribution only: while nothing is learned (start, discarded window) the
    /// trigger fraction is eps x learningFraction (in (0, 1]).
    double learningFraction = 0.2;
    /// LearnedRedistribution only: a window in which a bond broke other than by implosion is
    /// never learned from; false (the default) also drops what was learned before (rho -> 0,
    /// frozen deformation, trigger eps x learningFraction until a window is learned again),
    /// true keeps the last learned sensitivities and the full trigger (docs/physics.md,
    /// "Learned redistribution").
    bool keepLearnedAfterBreak = false;
    /// LearnedRedistribution only: output samples between equilibria are predicted by the
    /// learned platen sensitivity (convergence = last equilibrium + rhoPlaten Lambda(t)) instead
    /// of relaxing at every output time (the end state is relaxed regardless). Ignored (outputs
    /// relaxed) with the other models. Off by default: each output relaxation is also a fresh
    /// equilibrium for the model, so skipping it saves relaxations but lets the model drift
    /// further from the truth at equal eps; `agedem compare` shows the trade-off on a scene.
    bool predictOutputs = false;
};

struct ClockSettings {
    ClockKind kind = ClockKind::Event;
    double endTime = 0.0;             ///< s (> 0)
    std::vector<double> outputTimes;  ///< s, strictly increasing, in (0, endTime]
    engine::RelaxSettings relax;      ///< equilibrium criterion used after every event/step
    /// m: > 0 ends the run at the first equilibrium whose convergence exceeds it, with a last
    /// sample at that time (ClockReport::stoppedAtConvergence). A calibration trial that has
    /// left the measured range stops there instead of simulating the rest of the shift range
    /// (docs/calibration.md, "Stopping a trial"). 0 = never.
    double stopConvergence = 0.0;
    /// s: > 0 pauses the run at the first clean point after an output sample at or beyond this
    /// time. A checkpoint is written there (when `checkpoint.write` is set) and the run ends,
    /// not completed, with ClockReport::paused; resumed, it continues as the uninterrupted run.
    /// A calibration that needs a reference run only so far stops it there and can ask for more
    /// later (docs/calibration.md, "Covering a beta1"). Not part of a scene. 0 = never.
    double pauseAfterSample = 0.0;
    SteppedClockSettings stepped;  ///< validated when kind == Stepped
    EventClockSettings event;      ///< validated when kind == Event
    /// Called at every clean point of the loop (after each accepted equilibrium); the library
    /// never prints, app/ turns this into a progress line (empty = none).
    std::function<void(const ClockProgress&)> progress;
    /// Called with the simulation each time an output sample is recorded (the t = 0 equilibrium
    /// first), for snapshots such as ParaView files; the state is the sample's equilibrium
    /// unless outputs are predicted (EventClockSettings::predictOutputs). Empty = none.
    std::function<void(const engine::Simulation&, const ConvergenceSample&)> sampleObserver;
    /// Checkpoints at clean points (docs/checkpoints.md, "Clock state"); off unless write is set.
    struct Checkpoints {
        /// Receives the simulation and the loop state at a clean point; together they are
        /// everything resumeClock() needs. Exceptions propagate out of runClock.
        std::function<void(const engine::Simulation&, const ClockResumeState&)> write;
        /// s of wall time at least between two checkpoints (0 = every clean point).
        double wallInterval = 0.0;
        /// > 0: instead of the wall-time interval, every this-many-th clean point (so that
        /// tests are deterministic).
        long everyCleanPoints = 0;
    } checkpoint;
    /// Throws engine::ParameterError naming the key, e.g. "clock.endTime: must be > 0, got 0".
    void validate() const;
};

struct ConvergenceSample {
    double time = 0.0;  ///< s
    /// m: servo platen displacement along its normal since the t = 0 equilibrium (positive =
    /// platens approach; the wall normal points into the particles).
    double convergence = 0.0;
    double platenForce = 0.0;  ///< N (servo wall force)
    std::size_t failures = 0;  ///< bonds broken since t = 0 (excluding load application)
    /// Those failures by cause, indexed by engine::FailureCause (docs/physics.md, "Failure
    /// causes"; the paper's Fig. 12): they add up to `failures`.
    std::array<std::size_t, engine::kFailureCauseCount> failuresByCause{};
    std::size_t activeBonds = 0;
    /// Particles touching the servo platen with a compressive force (the paper's contact
    /// points, Fig. 11).
    std::size_t platenContacts = 0;
};

struct ClockReport {
    /// One per output time, plus the t = 0 equilibrium first; each taken after the relaxation
    /// at that time (so it reflects the bonds shrunk up to it).
    std::vector<ConvergenceSample> samples;
    std::size_t relaxations = 0;  ///< relax() calls after load application
    long relaxCycles = 0;         ///< summed cycles of those
    std::size_t failures = 0;     ///< bonds broken during the run (all causes, incl. t = 0)
    std::size_t loadApplicationFailures = 0;  ///< broken during the t = 0 relaxation
    double worstServoError = 0.0;  ///< max relative platen force error over accepted equilibria
    double wallSeconds = 0.0;      ///< s of wall-clock time, load application included
    /// s of wall-clock time of the t = 0 relaxation alone (the same for both clocks); the
    /// clock's own cost is wallSeconds - loadApplicationSeconds.
    double loadApplicationSeconds = 0.0;
    /// Servo platen position at the t = 0 equilibrium (m): the origin of every sample's
    /// convergence. With the platen's position before the load this gives the load
    /// application's own platen travel (scene::RunResult::loadApplicationTravel).
    engine::Vec3 platenAtLoad = engine::Vec3::Zero();
    double relaxSeconds = 0.0;  ///< s of wall time in the relaxations after load application
    /// s of wall time advancing the diameters: CVODE (event) or the corrosion steps (stepped),
    /// including the per-step stress evaluations and the load-model refills.
    double corrosionSeconds = 0.0;
    long steps = 0;  ///< stepped: corrosion steps; event: advance() calls
    /// event: what called each relaxation, so that a run shows where its cost goes (they sum
    /// to `relaxations`): a failure, the eps re-equilibration trigger, or an output time (the
    /// end included). The stepped clock relaxes once per step and leaves these at 0.
    std::size_t relaxationsAfterFailure = 0;
    std::size_t relaxationsAtTrigger = 0;
    std::size_t relaxationsAtOutput = 0;
    IntegratorStats integrator;  ///< event clock only
    /// event clock, learned redistribution: windows between equilibria learned from, and those
    /// discarded because a bond broke in them other than by implosion (LoadRedistribution.hpp).
    std::size_t windowsLearned = 0;
    std::size_t windowsDiscarded = 0;
    bool completed = false;  ///< reached endTime (or quiescent with all samples written)
    /// Ended by ClockSettings::stopConvergence (then also completed, with the last sample at
    /// the stop time rather than at an output time).
    bool stoppedAtConvergence = false;
    /// Ended by ClockSettings::pauseAfterSample: not completed, the state at its checkpoint.
    bool paused = false;
    std::string message;  ///< why it stopped
};

/// What the progress callback receives (ClockSettings::progress).
struct ClockProgress {
    double time = 0.0;             ///< simulated time reached, s
    double endTime = 0.0;          ///< s
    std::size_t failures = 0;      ///< bonds broken since the t = 0 equilibrium
    double convergence = 0.0;      ///< m, at the last equilibrium (ConvergenceSample's sign)
    double stopConvergence = 0.0;  ///< m, ClockSettings::stopConvergence (0 = none)
    std::size_t samples = 0;       ///< convergence samples so far (the t = 0 one included)
    double wallSeconds = 0.0;      ///< s of wall time of the run, before a resume included
    std::size_t checkpoints = 0;   ///< checkpoints written by this process
};

/// The state of a clock's loop at a clean point (docs/checkpoints.md, "Clock state"): with the
/// simulation saved at the same point, resumeClock() continues the run so that it ends with the
/// samples, failures and state hash of the uninterrupted run (wall-time fields excepted).
/// Clean points: the stepped clock between two steps; the event clock right after it has
/// refilled the load model and re-initialised CVODE from the equilibrium diameters.
struct ClockResumeState {
    ClockKind kind = ClockKind::Event;
    double time = 0.0;            ///< s, the simulation's time at the clean point
    ClockReport report;           ///< the report so far (wall times so far)
    std::size_t cleanPoints = 0;  ///< clean points passed (ClockSettings::Checkpoints)
    // Settings the loop state only makes sense with (checked by resumeClock).
    double endTime = 0.0;
    std::vector<double> outputTimes;
    // The run's reference platen position and counters.
    engine::Vec3 platen0 = engine::Vec3::Zero();
    engine::Vec3 normal = engine::Vec3::UnitZ();
    std::size_t failuresBefore = 0;     ///< failure log size before load application
    std::size_t failuresAfterLoad = 0;  ///< after it
    std::size_t nextOutput = 0;         ///< index of the next output time without a sample
    // Stepped clock: PSC's automatic step.
    bool needEstimate = true;
    double dtBase = 0.0;  ///< s
    long substeps = 0;
    /// Event clock: the load models and what the learned redistribution has learned (an
    /// opaque record, ClockCheckpoint.cpp).
    std::string eventModels;

    /// A versioned binary record; load() throws engine::ParameterError ("checkpoint: ...").
    void save(std::ostream& os) const;
    static ClockResumeState load(std::istream& is);
};

/// Runs the clock on a set-up simulation that has bonds and a servo platen (ParameterError
/// otherwise; also for invalid law or settings). Starts at t = 0 (sim.setTime(0)): relaxes
/// (load application; failures there are loadApplicationFailures), records the reference platen
/// position and the t = 0 sample, then advances physical time to endTime. A relaxation that
/// does not converge stops the run with completed = false and the engine's message.
ClockReport runClock(engine::Simulation& sim, const CorrosionLaw& law,
                     const ClockSettings& settings);

/// Continues a run from a checkpoint: sim is the simulation saved with `state`
/// (Simulation::loadState), settings and law those of the interrupted run (same endTime, output
/// times and clock kind, else ParameterError). No load application: the loop resumes at the
/// clean point; the report covers the whole run.
ClockReport resumeClock(engine::Simulation& sim, const CorrosionLaw& law,
                        const ClockSettings& settings, const ClockResumeState& state);

}  // namespace agedem::corrosion
