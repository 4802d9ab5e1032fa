#pragma once
/// A bonded-particle DEM system and its quasi-static solver.
///
/// A Simulation contains only the effects its set-up asks for: bonds, particle contacts, walls,
/// a servo platen, gravity, applied loads. An effect that was never enabled allocates nothing
/// and runs no loop. Mechanics is quasi-static: relax() integrates a damped pseudo-dynamics
/// (velocity Verlet in leapfrog form, Cundall local damping, density scaling) until the
/// unbalanced-force ratio is met. Physical time advances only through setTime() (the clocks in
/// corrosion/ own it); failures found during relaxation are stamped with the current time.

#include <agedem/engine/BondStore.hpp>
#include <agedem/engine/Events.hpp>
#include <agedem/engine/ParallelBond.hpp>
#include <agedem/engine/ParticleStore.hpp>
#include <agedem/engine/Random.hpp>
#include <agedem/engine/Wall.hpp>

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace agedem::engine {

namespace detail {
struct State;             // private state of a Simulation (engine/src/SimulationState.hpp)
class QuasiStaticSolver;  // implicit equilibrium (engine/src/QuasiStaticSolver.hpp)
struct StateIo;           // checkpoint serialization (engine/src/Serialization.cpp)
}  // namespace detail

/// How damped relaxation takes the kinetic energy out (docs/physics.md, "Damping").
enum class Damping : std::uint8_t {
    Local,  ///< Cundall local damping per degree of freedom (PFC's default)
    Fire,   ///< FIRE (Bitzek et al. 2006): inertial descent, velocities zeroed when going uphill
    /// Viscous damping at twice the frequency of the current motion, estimated each step from
    /// the Rayleigh quotient of the last step's force change (adaptive dynamic relaxation,
    /// Underwood 1983): near-critical damping of the mode that dominates the motion.
    AdaptiveViscous
};

struct IntegratorSettings {
    /// Step, s (pseudo-time when densityScaling). 0 = 1.0 with density scaling, else
    /// 0.2 x the critical step estimated from the physical masses.
    double dt = 0.0;
    /// Scale each particle's inertia so that dt is stable (PFC density scaling): only the path
    /// to equilibrium changes, not the equilibrium.
    bool densityScaling = true;
    /// Cundall local damping coefficient alpha in [0, 1): F_d = -alpha |F| sign(v) per dof.
    double localDamping = 0.7;
    /// Local damping (localDamping) or FIRE, whose constants are fixed (docs/physics.md,
    /// "Damping"). The servo platen keeps its own local damping either way.
    Damping damping = Damping::Local;
    /// Scaled mass = massSafety x (summed stiffness) x dt^2 (>= 1 keeps omega dt <= sqrt 2).
    double massSafety = 1.0;
    /// Verlet skin for neighbour lists, as a fraction of the mean particle radius (> 0).
    double skinFraction = 0.2;
    /// Worker threads for force and integration loops (0 = OpenMP default). Results do not
    /// depend on it: every per-particle sum is gathered in a fixed order.
    int threads = 0;
};

/// The unbalanced-force measure of the equilibrium criterion (docs/physics.md, "Equilibrium
/// criterion"). Mean: mean unbalanced load over the mean interaction force (PFC's ratio; a local
/// disturbance is diluted by the particle count). Max: the largest unbalanced load over the mean
/// interaction force, whose meaning does not depend on the model size.
enum class RatioKind : std::uint8_t { Mean, Max };

/// How relax() reaches equilibrium.
enum class EquilibriumMethod : std::uint8_t {
    /// Damped pseudo-dynamics of every particle (PFC's cycling), the baseline.
    DampedRelaxation,
    /// Newton iterations on the true residual with a sparse Cholesky factor of the tangent
    /// stiffness kept current by low-rank updates (docs/physics.md, "Implicit equilibrium");
    /// falls back to damped relaxation when it cannot converge.
    Implicit,
};

struct RelaxSettings {
    double ratio = 1e-4;  ///< unbalanced-force ratio to reach (> 0)
    RatioKind kind = RatioKind::Mean;
    long checkInterval = 100;  ///< cycles between convergence checks (> 0)
    long maxCycles = 50000;    ///< give up after this many cycles ("system may be failing")
    long minCycles = 0;        ///< never stop before this many cycles
    EquilibriumMethod method = EquilibriumMethod::DampedRelaxation;
    bool operator==(const RelaxSettings&) const = default;
};

struct RelaxResult {
    bool converged = false;
    long cycles = 0;
    double ratio = 0.0;                 ///< final unbalanced-force ratio
    double servoError = 0.0;            ///< final |F_wall - F_target| / F_target (0 without servo)
    long iterations = 0;                ///< implicit Newton iterations (0 for damped relaxation)
    long factorizations = 0;            ///< implicit: global factorizations of the stiffness
    std::size_t failures = 0;           ///< bonds broken during this relaxation
    std::size_t neighbourRebuilds = 0;  ///< contact candidate lists rebuilt during it
    std::string message;                ///< why it stopped, for logs
};

/// Aggregate diagnostics of the current state.
struct Diagnostics {
    double meanUnbalancedForce = 0.0;   ///< N, over free particles
    double maxUnbalancedForce = 0.0;    ///< N
    std::size_t worstParticle = 0;      ///< the particle with maxUnbalancedForce
    double meanInteractionForce = 0.0;  ///< N, over active bonds and touching contacts
    double maxInteractionForce = 0.0;   ///< N
    double kineticEnergy = 0.0;         ///< J with the current (possibly scaled) masses
    std::size_t touchingContacts = 0;
};

/// One touching contact (particle-particle or particle-wall), for output and tests.
struct ContactRecord {
    ParticleIndex i, j;  ///< particles (j == i for a wall contact)
    int wall;            ///< wall index, or -1 for a particle-particle contact
    double normalForce;  ///< N, compressive-positive
    Vec3 shearForce;     ///< N, on j (or on the particle for a wall contact)
    Vec3 point;          ///< contact point, m
};

class Simulation {
  public:
    Simulation();
    ~Simulation();
    Simulation(Simulation&&) noexcept;
    Simulation& operator=(Simulation&&) noexcept;
    /// A deep copy of the whole state (particles, bonds, contact and wall histories, servo,
    /// time, failure log): continuing the copy is bit-for-bit continuing the original. Explicit,
    /// so that no copy of a large system happens by accident (agedem compare shares one load
    /// application between its runs this way).
    Simulation clone() const;

    /// Writes the whole state that clone() copies as a versioned binary record
    /// (docs/checkpoints.md, "Simulation state"): set-up, particles, bonds with their histories,
    /// contact and wall histories, servo, loads, integrator settings, time, failure log and
    /// counters. The implicit solver's factor is not written: a loaded simulation refactors at
    /// its first implicit solve (docs/checkpoints.md, "What resumes bit for bit").
    void saveState(std::ostream& os) const;
    /// Reads a record written by saveState(). Continuing the result is bit-for-bit continuing
    /// the simulation that was saved (damped relaxation). Throws ParameterError
    /// ("checkpoint: ...") on a truncated, corrupt or foreign stream or an unknown version.
    static Simulation loadState(std::istream& is);

    // ---- set-up (before setup() or between runs) ----
    ParticleStore& particles() { return m_particles; }
    const ParticleStore& particles() const { return m_particles; }

    /// Enables parallel bonds (allocates the bond store) and returns it.
    BondStore& enableBonds();
    /// Creates a bond between i and j from a material (PFC5 conventions), at the current
    /// distance as rest length. Throws ParameterError for absent particles or bad material.
    BondIndex addBond(ParticleIndex i, ParticleIndex j, const BondMaterial& material, double sigmaC,
                      double tauC);
    /// Bonds every pair whose surface gap is <= gapTolerance (m), in increasing (i, j) order;
    /// strengths drawn per bond from `strengths` (PFC-style material genesis). Returns the count.
    std::size_t bondNeighbours(const BondMaterial& material, double gapTolerance,
                               const StrengthDistribution& strengths);
    BondStore* bonds() { return m_bonds.get(); }
    const BondStore* bonds() const { return m_bonds.get(); }

    /// Enables particle-particle linear frictional contacts.
    void enableContacts(const ContactMaterial& material);
    bool hasContacts() const;
    /// Adds a rigid wall with its own contact material; returns its index.
    std::size_t addWall(const Wall& wall, const ContactMaterial& material);
    std::size_t wallCount() const;
    Wall& wall(std::size_t w);
    const Wall& wall(std::size_t w) const;
    /// Summed normal contact force of the particles on wall w, N (>= 0, compressive).
    double wallForce(std::size_t w) const;
    /// Particles touching wall w with a compressive force at the last force evaluation (the
    /// paper's "contact points" on a platen, Fig. 11).
    std::size_t wallContactCount(std::size_t w) const;

    void enableServo(const ServoSettings& servo);
    bool hasServo() const;
    const ServoSettings& servo() const;
    void setServoTarget(double forceN);
    /// Relative servo force error |F_wall - F_target| / F_target.
    double servoError() const;

    /// Adds the lateral-pressure effect (a traction on the side of a z-cylinder); carriers are
    /// chosen at setup(). Throws ParameterError for a non-positive radius or non-finite pressure.
    void enableLateralPressure(const LateralPressure& lateral);
    /// Summed magnitude of the lateral-pressure forces, N (pressure x loaded side area); 0
    /// without the effect.
    double lateralForce() const;
    /// Side area that carries the lateral pressure, m^2 (set at setup()).
    double lateralArea() const;
    /// The lateral-pressure force of every carrier particle (storage index, N).
    std::vector<std::pair<ParticleIndex, Vec3>> lateralLoads() const;

    void setGravity(const Vec3& g);  ///< m/s^2; (0,0,0) disables the effect
    /// Constant external force (N) and torque (N m) on particle p (adds an applied-load effect).
    void applyLoad(ParticleIndex p, const Vec3& force, const Vec3& torque = Vec3::Zero());

    void setIntegrator(const IntegratorSettings& s);
    const IntegratorSettings& integrator() const { return m_integrator; }
    /// Worker threads from now on (0 = OpenMP default), without a new setup(): results do not
    /// depend on the thread count, so a run resumed from a checkpoint may use the cores of the
    /// machine it continues on. Throws ParameterError when threads < 0.
    void setThreads(int threads);

    /// Validates the set-up and builds the per-hook effect lists, neighbour lists and scaled
    /// inertias. Called automatically by the first cycle() or relax().
    void setup();

    // ---- running ----
    /// Evaluates all forces (no motion). Bonds over strength break here and are logged.
    void computeForces();
    /// One damped pseudo-dynamic step: forces, motion, servo.
    void cycle();
    /// Relaxes to equilibrium (and servo target, when a servo exists).
    RelaxResult relax(const RelaxSettings& settings);
    Diagnostics diagnostics() const;
    /// Volume-averaged stress of the particle interactions (bonds and particle contacts) over
    /// `volume` (m^3, > 0), Pa, tension-positive: sigma = -(1/V) sum_c f_c (x) l_c, f_c the force
    /// on the second particle, l_c the branch vector to it (Love-Weber; docs/physics.md,
    /// "Lateral pressure"). Uses the last force evaluation.
    Eigen::Matrix3d interactionStress(double volume) const;

    /// Physical time, s. Only the corrosion clocks move it.
    double time() const { return m_time; }
    void setTime(double t) { m_time = t; }

    /// Failure log (append-only during a run).
    const std::vector<BondFailure>& failures() const { return m_failures; }
    /// Breaks bond b now with the given cause (used by the corrosion clocks).
    void breakBond(BondIndex b, FailureCause cause);
    /// Sets the radius of bond b (m); forces follow at the next evaluation.
    void setBondRadius(BondIndex b, double rb);

    /// Current deformation and stresses of bond b (from the last force evaluation's geometry).
    pbond::Deformation bondDeformation(BondIndex b) const;
    pbond::Stress bondStress(BondIndex b) const;
    /// Loads bond b carries at its current deformation (all zero for a broken bond), for
    /// outputs such as force chains.
    pbond::Loads bondLoads(BondIndex b) const;

    /// Names of the effects this simulation runs, in evaluation order ("bonds", "contacts",
    /// "walls", "servo", "gravity", "loads"). Effects not listed allocate nothing and run no loop.
    std::vector<std::string> effects() const;

    /// Touching contacts at the last force evaluation.
    std::vector<ContactRecord> contactRecords() const;

    /// 64-bit FNV-1a hash (storage order) of positions, velocities, bond state (for determinism).
    std::uint64_t stateHash() const;

    /// Bond evaluations done so far (for throughput reporting).
    std::uint64_t bondEvaluations() const { return m_bondEvaluations; }
    std::uint64_t cyclesDone() const { return m_cycles; }

  private:
    friend class detail::QuasiStaticSolver;
    friend struct detail::StateIo;
    Simulation(const Simulation& other);
    RelaxResult relaxDamped(const RelaxSettings& settings);
    /// computeForces(); with a step, the bond and contact histories are first advanced over it
    /// for the motion just made, in the same pass (cycle()).
    void evaluateForces(std::optional<double> advanceOver);
    /// The unbalanced-force ratio of `kind` at the last force evaluation; false if non-finite.
    bool unbalancedRatio(RatioKind kind, double& ratio) const;
    /// Moves every free particle by field(p, du, dtheta) (false = stays) and the servo platen by
    /// platenShift along its normal as one kinematic step, updates the shear, twist and bending
    /// histories for that motion, leaves everything at rest and evaluates the forces.
    using DisplacementField = std::function<bool(std::size_t, Vec3&, Vec3&)>;
    void applyDisplacement(const DisplacementField& field, double platenShift);
    /// Breaks the bonds the last force evaluation (with failures deferred) found over
    /// strength, logs them as tension or shear failures and re-evaluates the forces.
    std::size_t breakPendingFailures();
    /// Appends the failure record of bond b (stresses at the current state) to the log.
    void recordFailure(BondIndex b, FailureCause cause);
    /// Logs and breaks the bonds the last bond force pass found at or over strength.
    void breakFailingBonds();

    ParticleStore m_particles;
    std::unique_ptr<BondStore> m_bonds;
    std::unique_ptr<detail::State> m_state;
    IntegratorSettings m_integrator;
    std::vector<BondFailure> m_failures;
    double m_time = 0.0;
    std::uint64_t m_bondEvaluations = 0;
    std::uint64_t m_cycles = 0;
};

}  // namespace agedem::engine
