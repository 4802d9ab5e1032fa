#pragma once
/// Event-driven integration of the corroding bond diameters between two equilibria
/// (docs/physics.md, "Event clock").
///
///     dD_i/dt = -beta1 exp(beta2 sigma_i(D)/sigma_c,i)   for corroding bonds, 0 otherwise
///
/// with sigma_i(D) from a BondLoadModel (frozen deformation, frozen load, or the learned
/// redistribution, in which a bond's stress also depends on the load the others shed). One
/// CVODE instance (a CvodeSession, BDF + CVDiag) over the bonds that corrode at reinit() plus,
/// with a coupled model, the *watched* bonds below sigma_a (CorrodingBonds::watch). Root
/// functions, five per equation, all normalised and all crossing *downwards*
/// (CVodeSetRootDirection -1):
///
///     tension        1 - sigma/sigma_c
///     shear          1 - tau/tau_c
///     implosion      D/D0 - lambda_imp
///     trigger        (D/D0)^2 - ((D_eq/D0)^2 - eps)   (re-equilibration; +1 when eps = 0)
///     deactivation   (sigma - sigma_a)/sigma_c   (stress fell below activation: rate -> 0);
///                    for a watched bond (sigma_a - sigma)/sigma_c (activation: rate 0 -> law)
///
/// Roots that must not fire are held at +1 (never exactly 0: CVODE errors on roots that stay at
/// zero). The right-hand side never tests thresholds (CVODE guide: smooth extension across the
/// discontinuity). A bond that fails keeps its rate at failure as a constant: y' stays
/// continuous, so failures need no CVODE restart (its equation is then a dummy; diameters()
/// keeps D at failure). Only a rate that jumps, deactivation or activation, restarts CVODE
/// internally (CVodeReInit) before advance() continues.
///
/// The re-equilibration trigger is a root function (exact location, no per-step overshoot):
/// advance() stops with Reequilibrate at the first instant any corroding bond's area fraction
/// (D/D0)^2 has dropped by eps since the last reinit().
///
/// Typical use by the event clock:
///
///     integrator.reinit(t, D);                 // after each equilibrium, frozen data refilled
///     auto r = integrator.advance(tNextOutput);
///     switch (r.status) { Failure: break r.failures, relax, refill, reinit; Reequilibrate:
///     relax, refill, reinit; StopTime: write output; Quiescent: nothing left to corrode }

#include <agedem/corrosion/BondLoadModel.hpp>
#include <agedem/corrosion/CorrosionLaw.hpp>
#include <agedem/corrosion/CvodeSession.hpp>
#include <agedem/engine/Events.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace agedem::corrosion {

struct DiameterIntegratorSettings {
    CvodeMethod method = CvodeMethod::BdfDiagonal;
    /// CVODE relative tolerance on D (> 0). The failure-time error it buys is bounded by the
    /// single-bond oracle tests (tests/corrosion/SingleBondOracleTest.cpp); blow-up under a
    /// frozen load is the worst case and needs the tightest tolerance.
    double relTol = 1e-8;
    /// Absolute tolerance per bond = absTolFraction x D0_i (m): a vector atol, so that bonds of
    /// very different sizes (half-grain vs contact disk) are resolved alike (> 0).
    double absTolFraction = 1e-12;
    /// eps: stop with Reequilibrate when any corroding bond's area fraction (D/D0)^2 has dropped
    /// by eps since the last reinit() (0 = off; in [0, 1)). Relative to the initial
    /// area (the stiffness change the frozen load model ignores), so dying bonds do not dominate.
    double reequilibrationFraction = 0.0;
    /// Guard against runaway integrations: SolverError after this many internal steps in one
    /// advance() call (> 0).
    long maxStepsPerAdvance = 10'000'000;

    void validate() const;  ///< throws engine::ParameterError ("corrosion.integrator.relTol: ...")
};

/// Which limit a bond reached.
enum class FailureLimit : std::uint8_t {
    Tension,    ///< sigma(D) reached sigma_c
    Shear,      ///< tau(D) reached tau_c
    Implosion,  ///< D fell to lambda_imp D0
};

struct CorrosionFailure {
    engine::BondIndex bond = 0;  ///< slot in the bond arrays
    double time = 0.0;           ///< s
    FailureLimit limit = FailureLimit::Tension;
    double diameter = 0.0;  ///< D at failure, m
    double sigma = 0.0;     ///< Pa, tension-positive
    double tau = 0.0;       ///< Pa
    /// The bond was corroding: its own shrinking section took it to the limit. False for a
    /// watched bond overloaded by the load shed elsewhere (a coupled load model).
    bool corroding = true;
    double diameter0 = 0.0;  ///< D at bonding, m
    /// Cause to log in engine::BondFailure: Implosion, else engine::strengthFailureCause (the
    /// rule the engine applies to the same failure in a relaxation, docs/physics.md, "Failure
    /// causes").
    engine::FailureCause cause() const {
        if (limit == FailureLimit::Implosion) return engine::FailureCause::Implosion;
        return engine::strengthFailureCause(limit == FailureLimit::Shear, diameter, diameter0);
    }
};

enum class AdvanceStatus : std::uint8_t {
    Failure,  ///< one or more bonds failed at `time` (all of them in `failures`)
    /// A corroding D shrank by eps (bonds in `triggered`): relax and reinit. Also, with
    /// `triggered` empty, when nothing corrodes any more but a bond that stopped at sigma_a
    /// waits for an equilibrium (coupled models: the shed load may have lifted it again).
    Reequilibrate,
    StopTime,   ///< reached the requested stop time; no event before it
    Quiescent,  ///< no bond corrodes: nothing will ever happen (time = +inf)
};

struct AdvanceResult {
    AdvanceStatus status = AdvanceStatus::StopTime;
    double time = 0.0;                         ///< s; +inf for Quiescent
    std::vector<CorrosionFailure> failures;    ///< every bond failing at `time`
    std::vector<engine::BondIndex> triggered;  ///< bonds that hit the eps trigger at `time`
};

struct IntegratorStats {
    long steps = 0;      ///< CVODE internal steps (all sessions)
    long rhsEvals = 0;   ///< right-hand-side evaluations (all sessions)
    long rootEvals = 0;  ///< root-function evaluations (all sessions)
    long reinits = 0;    ///< CVodeReInit calls (public and internal)
    long sessions = 0;   ///< CvodeSession constructions (size changes)
};

class DiameterIntegrator final : private CvodeProblem {
  public:
    /// bonds and model are not owned; they must outlive the integrator. The clock refills
    /// their arrays in place after each equilibrium and then calls reinit().
    DiameterIntegrator(const CorrosionLaw& law, const CorrodingBonds& bonds,
                       const BondLoadModel& model, const DiameterIntegratorSettings& settings = {});
    ~DiameterIntegrator() override;
    DiameterIntegrator(const DiameterIntegrator&) = delete;
    DiameterIntegrator& operator=(const DiameterIntegrator&) = delete;

    /// (Re)starts at time t (s) with diameters d (m, one per slot): the frozen loads, strengths or
    /// bond set changed (right-hand side jumped). Resets the eps-trigger reference to d. A bond
    /// already at or over a limit is reported by the next advance() as failing at t. The CVODE
    /// session is recreated if the number of slots changed (compaction), else CVodeReInit.
    /// triggerFraction >= 0 replaces settings.reequilibrationFraction until the next reinit()
    /// (the clock's short learning windows); < 0 keeps the setting.
    void reinit(double t, std::span<const double> d, double triggerFraction = -1.0);

    /// Integrates from time() towards tStop (s, may be +inf) and stops at the first event.
    /// Failed bonds are switched off internally (rate 0), so calling advance() again without
    /// reinit() continues consistently with frozen loads (the caller still breaks them in the
    /// engine). Throws SolverError on a CVODE failure.
    AdvanceResult advance(double tStop);

    double time() const { return m_t; }
    /// Diameters at time(), m.
    std::span<const double> diameters() const { return m_d; }
    /// True while bond i corrodes (intact, sigma >= sigma_a, not failed).
    bool isCorroding(std::size_t i) const { return m_state[i] == SlotState::Corroding; }
    std::size_t corrodingCount() const;
    IntegratorStats stats() const;
    /// Makes stats() continue from `s` (a resumed run, docs/checkpoints.md): call right after
    /// the reinit() that re-creates the state the interrupted run had when it recorded `s`.
    void restoreStats(const IntegratorStats& s);

    /// Limits watched per bond (docs/physics.md, "Event clock"): tension, shear, implosion,
    /// trigger, (de)activation. CVODE sees two root functions per bond: the minimum of the
    /// first four, and the (de)activation.
    static constexpr std::size_t kLimitsPerBond = 5;
    static constexpr std::size_t kRootsPerBond = 2;

  private:
    enum RootKind : std::size_t { kTension = 0, kShear, kImplosion, kTrigger, kDeactivation };
    using Limits = std::array<double, kLimitsPerBond>;
    /// The normalised limit functions of system entry k at diameter d (all > 0 while none is
    /// reached; held ones at +1), with the load model prepared for the state being evaluated.
    Limits limitsOf(std::size_t k, double d) const;
    /// Idle: not integrated (not intact, below sigma_a, or switched off). Corroding: in the
    /// CVODE system with the law's rate; its diameter is y - m_offset. Watched: below sigma_a,
    /// its diameter frozen in m_d, in the system with its tension, shear and activation roots
    /// (CorrodingBonds::watch with coupled models, or a corroding bond that fell below sigma_a).
    /// Spent: failed since the last restart, roots held. A Watched or Spent entry's y is a
    /// dummy that moves at a constant rate, the law's at sigma_a (Watched) or at failure
    /// (Spent), so that y' is continuous through every switch and no switch restarts CVODE
    /// (docs/physics.md, "Event clock").
    enum class SlotState : std::uint8_t { Idle, Corroding, Watched, Spent };

    void rhs(double t, std::span<const double> y, std::span<double> ydot) override;
    void roots(double t, std::span<const double> y, std::span<double> g) override;
    double stressEvalDiameter(std::size_t i, double d) const;
    double rateAt(std::size_t i, double d, double logBeta1) const;  ///< dD/dt of slot i, m/s
    /// Diameter of system entry k at the CVODE state value yk, m.
    double diameterOf(std::size_t k, double yk) const;
    /// Scatters the system state y into m_trial (per slot) and calls the model's prepare().
    void prepareModel(std::span<const double> y);
    void restartSession(double t);
    double timeScaleGuess() const;
    void accumulateStats();

    CorrosionLaw m_law;
    const CorrodingBonds* m_bonds;
    const BondLoadModel* m_model;
    DiameterIntegratorSettings m_settings;
    std::optional<CvodeSession> m_session;
    /// True until the first CVODE step of a (re)initialised session: the only call whose tout
    /// CVODE reads in one-step mode (for the first step's size), so the only one that needs
    /// timeScaleGuess().
    bool m_firstStep = true;
    std::vector<double> m_d;                  ///< per slot, m
    std::vector<double> m_dRef;               ///< per slot: trigger reference, m
    std::vector<SlotState> m_state;           ///< per slot
    std::vector<double> m_spentRate;          ///< per slot: dD/dt frozen at failure, m/s
    std::vector<double> m_waitRate;           ///< per slot: dD/dt of the law at sigma_a, m/s
    std::vector<double> m_offset;             ///< per system entry: y - D of a corroding bond, m
    std::vector<std::uint8_t> m_deactivated;  ///< per slot: fell below sigma_a since reinit()
    std::vector<std::size_t> m_system;        ///< slot of each CVODE equation
    std::vector<double> m_y;                  ///< CVODE initial state (system order), m
    std::vector<double> m_trial;              ///< per slot: diameters at the evaluation point, m
    std::vector<int> m_rootsFound;
    std::vector<double> m_absTol;
    std::vector<CorrosionFailure> m_pending;
    double m_t = 0.0;
    double m_eps = 0.0;      // trigger fraction of the current interval
    IntegratorStats m_done;  // stats of destroyed sessions
    long m_reinits = 0;
};

}  // namespace agedem::corrosion
