#include <agedem/corrosion/DiameterIntegrator.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace agedem::corrosion {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Stop time handed to CVODE when the caller asks for +inf (CVODE needs a finite value).
constexpr double kFarFuture = 1e300;
/// Cap on sigma/sigma_c inside the right-hand side. Failure is at 1; larger ratios are only seen
/// in rejected trial steps beyond a root, and capping keeps the extension smooth and finite.
constexpr double kMaxStressRatio = 2.0;
/// Held value of a root function that must never cross (broken / inactive bonds).
constexpr double kHeld = 1.0;
/// Limits of one bond within this of the lowest at its root count as reached together (the
/// limits are normalised to O(1); CVODE locates a root to about 1e-13 of t).
constexpr double kSimultaneous = 1e-9;
/// Half-width of the (de)activation band, as a fraction of sigma_c: a bond activates at
/// sigma_a + kSwitchBand sigma_c and deactivates at sigma_a - kSwitchBand sigma_c, so that the
/// (de)activation function of a bond that just switched, or starts a session at sigma_a, is at
/// least kSwitchBand and never exactly 0, where CVODE cannot tell the direction of a root. The
/// law's rate differs across the band by a factor exp(2 beta2 kSwitchBand), 1 to round-off.
constexpr double kSwitchBand = 1e-9;

void requireSetting(bool ok, const char* name, const char* what, double value) {
    engine::require(ok, std::string("corrosion.integrator.") + name, what, value);
}

}  // namespace

void DiameterIntegratorSettings::validate() const {
    requireSetting(relTol > 0.0 && relTol < 1.0, "relTol", "must be in (0, 1)", relTol);
    requireSetting(absTolFraction > 0.0 && absTolFraction < 1.0, "absTolFraction",
                   "must be in (0, 1)", absTolFraction);
    requireSetting(reequilibrationFraction >= 0.0 && reequilibrationFraction < 1.0,
                   "reequilibrationFraction", "must be in [0, 1)", reequilibrationFraction);
    requireSetting(maxStepsPerAdvance > 0, "maxStepsPerAdvance", "must be > 0",
                   static_cast<double>(maxStepsPerAdvance));
}

DiameterIntegrator::DiameterIntegrator(const CorrosionLaw& law, const CorrodingBonds& bonds,
                                       const BondLoadModel& model,
                                       const DiameterIntegratorSettings& settings)
    : m_law(law), m_bonds(&bonds), m_model(&model), m_settings(settings) {
    m_law.validate();
    m_settings.validate();
}

DiameterIntegrator::~DiameterIntegrator() = default;

std::size_t DiameterIntegrator::corrodingCount() const {
    return static_cast<std::size_t>(
        std::count(m_state.begin(), m_state.end(), SlotState::Corroding));
}

double DiameterIntegrator::stressEvalDiameter(std::size_t i, double d) const {
    // Trial states beyond the implosion root may have tiny or negative D: keep the stress finite.
    return std::max(d, 0.5 * m_law.implosionFraction * m_bonds->diameter0[i]);
}

void DiameterIntegrator::rhs(double /*t*/, std::span<const double> y, std::span<double> ydot) {
    // Paper Eq. 1: dD/dt = -beta1 exp(beta2 sigma(D)/sigma_c), smoothly extended past every
    // threshold (no tests here: the root functions find them; docs/physics.md, "Event clock").
    // y holds only the bonds of the system (m_system); a bond that failed since the last restart
    // keeps its rate at failure, so the right-hand side stays continuous and CVODE needs no
    // restart (its y entry is then a dummy: m_d keeps the diameter at failure).
    // A watched bond's entry is a dummy too, moving at the law's rate at sigma_a, which is where
    // it switches to corroding or back: y' is continuous through every (de)activation.
    const double logBeta1 = std::log(m_law.beta1);
    prepareModel(y);
    for (std::size_t k = 0; k < y.size(); ++k) {
        const std::size_t i = m_system[k];
        switch (m_state[i]) {
            case SlotState::Corroding:
                ydot[k] = rateAt(i, y[k] - m_offset[k], logBeta1);
                break;
            case SlotState::Spent:
                ydot[k] = m_spentRate[i];
                break;
            case SlotState::Watched:
                ydot[k] = m_waitRate[i];
                break;
            default:
                ydot[k] = 0.0;
                break;
        }
    }
}

double DiameterIntegrator::diameterOf(std::size_t k, double yk) const {
    const std::size_t i = m_system[k];
    return m_state[i] == SlotState::Corroding ? yk - m_offset[k] : m_d[i];
}

void DiameterIntegrator::prepareModel(std::span<const double> y) {
    if (!m_model->coupled()) return;  // frozen models: no per-evaluation work
    // A failed (spent) bond keeps its diameter at failure, so the shed load, like y', stays
    // continuous without a restart; the clock accounts for the rest of its load at the next
    // equilibrium (an imploded bond's rest is at most lambda_imp^2 of it).
    for (std::size_t k = 0; k < y.size(); ++k) m_trial[m_system[k]] = diameterOf(k, y[k]);
    m_model->prepare(m_trial);
}

double DiameterIntegrator::rateAt(std::size_t i, double d, double logBeta1) const {
    const double sigma = m_model->stress(i, stressEvalDiameter(i, d)).sigma;
    const double ratio = std::min(sigma / m_bonds->sigmaC[i], kMaxStressRatio);
    return -clampedExp(logBeta1 + m_law.beta2 * ratio);
}

namespace {
/// (D/D0)^2 - ((Dref/D0)^2 - eps): crosses zero downwards when the area fraction has lost eps.
double trigger(double d, double dRef, double d0, double eps) {
    const double a = d / d0, aRef = dRef / d0;
    return a * a - (aRef * aRef - eps);
}
}  // namespace

DiameterIntegrator::Limits DiameterIntegrator::limitsOf(std::size_t k, double d) const {
    const std::size_t i = m_system[k];
    Limits g;
    g.fill(kHeld);
    if (m_state[i] != SlotState::Corroding && m_state[i] != SlotState::Watched) return g;
    const engine::pbond::Stress s = m_model->stress(i, stressEvalDiameter(i, d));
    const double sigmaC = m_bonds->sigmaC[i];
    g[kTension] = 1.0 - s.sigma / sigmaC;
    g[kShear] = 1.0 - s.tau / m_bonds->tauC[i];
    if (m_state[i] == SlotState::Watched) {
        // Not corroding, but its stress moves with the load shed elsewhere (a coupled load
        // model): watch its strength limits and its activation (sigma rising past sigma_a).
        // A bond that fell below sigma_a in this session waits for the next equilibrium: its
        // stress can sit at sigma_a (its own thinning lowers it, the shed load raises it), and
        // watched for activation it would switch on and off without end.
        g[kDeactivation] = m_deactivated[i] != 0
                               ? kHeld
                               : (m_law.activationStress - s.sigma) / sigmaC + kSwitchBand;
        return g;
    }
    g[kImplosion] = d / m_bonds->diameter0[i] - m_law.implosionFraction;
    // Re-equilibration trigger on the bond's stiffness (kn_bar A ~ D^2) relative to its
    // initial value (docs/physics.md, "Event clock"): fires when (D/D0)^2 has dropped by eps
    // since the last equilibrium, so a bond near the end of its life (little stiffness left
    // to redistribute) does not dominate the trigger the way a relative test on D would.
    g[kTrigger] = m_eps > 0.0 ? trigger(d, m_dRef[i], m_bonds->diameter0[i], m_eps) : kHeld;
    g[kDeactivation] = (s.sigma - m_law.activationStress) / sigmaC + kSwitchBand;
    return g;
}

void DiameterIntegrator::roots(double /*t*/, std::span<const double> y, std::span<double> g) {
    // Two root functions per bond: the minimum of its strength, implosion and trigger limits
    // (it crosses zero downwards when the first of them does; advance() tells which from the
    // limits at the root), and its (de)activation, kept apart because a bond that just switched
    // has that function at the switch band's width, next to 0: inside the minimum it would be
    // the minimum and hide the bond's other limits (docs/physics.md, "Event clock").
    prepareModel(y);
    for (std::size_t k = 0; k < y.size(); ++k) {
        const Limits l = limitsOf(k, diameterOf(k, y[k]));
        g[kRootsPerBond * k] = *std::min_element(l.begin(), l.begin() + kDeactivation);
        g[kRootsPerBond * k + 1] = l[kDeactivation];
    }
}

void DiameterIntegrator::accumulateStats() {
    if (!m_session) return;
    const CvodeStats s = m_session->stats();
    m_done.steps += s.steps;
    m_done.rhsEvals += s.rhsEvals;
    m_done.rootEvals += s.rootEvals;
}

IntegratorStats DiameterIntegrator::stats() const {
    IntegratorStats out = m_done;
    if (m_session) {
        const CvodeStats s = m_session->stats();
        out.steps += s.steps;
        out.rhsEvals += s.rhsEvals;
        out.rootEvals += s.rootEvals;
    }
    out.reinits = m_reinits;
    return out;
}

void DiameterIntegrator::restoreStats(const IntegratorStats& s) {
    // The current session's own counters (zero right after a reinit) stay on top of m_done.
    IntegratorStats live;
    if (m_session) {
        const CvodeStats c = m_session->stats();
        live.steps = c.steps;
        live.rhsEvals = c.rhsEvals;
        live.rootEvals = c.rootEvals;
    }
    m_done.steps = s.steps - live.steps;
    m_done.rhsEvals = s.rhsEvals - live.rhsEvals;
    m_done.rootEvals = s.rootEvals - live.rootEvals;
    m_done.sessions = s.sessions;
    m_reinits = s.reinits;
}

void DiameterIntegrator::restartSession(double t) {
    // The system is the bonds corroding now; failed and idle slots are left out, so the cost of
    // a step (right-hand side, roots, norms) scales with the corroding bonds, not all bonds.
    m_system.clear();
    for (std::size_t i = 0; i < m_state.size(); ++i)
        if (m_state[i] == SlotState::Corroding || m_state[i] == SlotState::Watched)
            m_system.push_back(i);
    for (std::size_t i = 0; i < m_state.size(); ++i)
        if (m_state[i] == SlotState::Spent) m_state[i] = SlotState::Idle;
    const std::size_t n = m_system.size();
    m_y.resize(n);
    for (std::size_t k = 0; k < n; ++k) m_y[k] = m_d[m_system[k]];
    m_offset.assign(n, 0.0);
    accumulateStats();
    if (m_session && m_session->size() == n) {
        m_session->reinit(t, m_y);
        ++m_reinits;
    } else {
        m_session.reset();  // SUNDIALS 6.4 cannot resize: recreate
        m_session.emplace(n, n * kRootsPerBond, static_cast<CvodeProblem&>(*this), t, m_y,
                          CvodeOptions{m_settings.method, 100000, 0.0});
        m_session->setRootDirection(std::vector<int>(n * kRootsPerBond, -1));
        m_rootsFound.assign(n * kRootsPerBond, 0);
        ++m_done.sessions;
    }
    m_absTol.resize(n);
    for (std::size_t k = 0; k < n; ++k)
        m_absTol[k] = m_settings.absTolFraction * m_bonds->diameter0[m_system[k]];
    m_session->setTolerances(m_settings.relTol, m_absTol);
    m_firstStep = true;
}

void DiameterIntegrator::reinit(double t, std::span<const double> d, double triggerFraction) {
    const std::size_t n = d.size();
    if (m_bonds->size() != n || m_bonds->sigmaC.size() != n || m_bonds->tauC.size() != n ||
        m_bonds->intact.size() != n || m_model->size() != n)
        throw engine::ParameterError(
            "corrosion.integrator.reinit: diameters, bonds and load model sizes differ");
    if (!std::isfinite(t))
        throw engine::ParameterError("corrosion.integrator.reinit: t not finite");
    m_t = t;
    m_eps = triggerFraction >= 0.0 ? triggerFraction : m_settings.reequilibrationFraction;
    m_d.assign(d.begin(), d.end());
    m_dRef = m_d;
    m_state.assign(n, SlotState::Idle);
    m_spentRate.assign(n, 0.0);
    m_waitRate.assign(n, 0.0);
    m_deactivated.assign(n, 0);
    const double logBeta1 = std::log(m_law.beta1);
    for (std::size_t i = 0; i < n; ++i)
        if (m_bonds->intact[i])
            m_waitRate[i] = -clampedExp(
                logBeta1 + m_law.beta2 * std::min(m_law.activationStress / m_bonds->sigmaC[i],
                                                  kMaxStressRatio));
    m_trial = m_d;
    if (m_model->coupled()) m_model->prepare(m_trial);
    m_pending.clear();
    for (std::size_t i = 0; i < n; ++i) {
        if (!m_bonds->intact[i]) continue;
        const double di = m_d[i];
        const engine::pbond::Stress s = m_model->stress(i, std::max(di, 0.0));
        CorrosionFailure f{static_cast<engine::BondIndex>(i),
                           t,
                           FailureLimit::Tension,
                           di,
                           s.sigma,
                           s.tau,
                           m_law.isActive(s.sigma),
                           m_bonds->diameter0[i]};
        // Limits already met at t (e.g. sigma within rounding of sigma_c): fail now, not via
        // a root (CVODE only sees sign changes).
        if (di <= m_law.implosionFraction * m_bonds->diameter0[i]) {
            f.limit = FailureLimit::Implosion;
            m_pending.push_back(f);
        } else if (s.sigma >= m_bonds->sigmaC[i]) {
            f.limit = FailureLimit::Tension;
            m_pending.push_back(f);
        } else if (s.tau >= m_bonds->tauC[i]) {
            f.limit = FailureLimit::Shear;
            m_pending.push_back(f);
        } else if (m_law.isActive(s.sigma)) {
            m_state[i] = SlotState::Corroding;
        } else if (m_model->coupled() && i < m_bonds->watch.size() && m_bonds->watch[i]) {
            m_state[i] = SlotState::Watched;
        }
    }
    if (corrodingCount() > 0) restartSession(t);
}

double DiameterIntegrator::timeScaleGuess() const {
    // Smallest constant-rate time to implosion: only a scale for CVODE's first step.
    // (The model was prepared at the last evaluation point, close enough for a scale.)
    double tMin = kInf;
    for (const std::size_t i : m_system) {
        if (m_state[i] != SlotState::Corroding) continue;
        const double s = m_model->stress(i, m_d[i]).sigma;
        const double dd = m_d[i] - m_law.implosionFraction * m_bonds->diameter0[i];
        tMin = std::min(tMin, m_law.timeToShrink(dd, s, m_bonds->sigmaC[i]));
    }
    return tMin;
}

AdvanceResult DiameterIntegrator::advance(double tStop) {
    AdvanceResult result;
    if (std::isnan(tStop) || tStop < m_t)
        throw engine::ParameterError("corrosion.integrator.advance: tStop must be >= time()");
    if (!m_pending.empty()) {
        result.status = AdvanceStatus::Failure;
        result.time = m_t;
        result.failures = std::move(m_pending);
        m_pending.clear();
        return result;
    }
    long steps = 0;
    for (;;) {
        if (corrodingCount() == 0) {
            // A bond stopped at sigma_a waits for the next equilibrium, but the load shed since
            // then may have lifted it past sigma_a again: with nothing left to shed, only an
            // equilibrium can tell whether the model is quiescent.
            if (m_model->coupled() &&
                std::find(m_deactivated.begin(), m_deactivated.end(), 1) != m_deactivated.end()) {
                result.status = AdvanceStatus::Reequilibrate;
                result.time = m_t;
                return result;
            }
            // Nothing corrodes: D is frozen, no event can happen. Never call CVODE here.
            if (std::isinf(tStop)) {
                result.status = AdvanceStatus::Quiescent;
                result.time = kInf;
            } else {
                m_t = tStop;
                result.status = AdvanceStatus::StopTime;
                result.time = tStop;
            }
            return result;
        }
        if (tStop == m_t) {
            result.status = AdvanceStatus::StopTime;
            result.time = m_t;
            return result;
        }
        const double stop = std::min(tStop, kFarFuture);
        // After a root return CVODE's internal time may already lie beyond the root (it reports
        // the interpolated root state); a stop time behind it is illegal, so restart at the root.
        if (stop < m_session->currentTime()) restartSession(m_t);
        m_session->setStopTime(stop);
        // In one-step mode CVODE reads tout on the first call of a session only (the scale of
        // its first step); later calls pass the stop time, and skip the O(bonds) guess.
        double tout = stop;
        if (m_firstStep) {
            // CVODE refuses a first output time within twice the round-off of t (CV_TOO_CLOSE),
            // which a bond very near its limit, or a very fast rate late in a run, would ask
            // for: such a limit is found by the first step's root search anyway.
            const double resolution = 4.0 * std::numeric_limits<double>::epsilon() * std::abs(m_t);
            if (stop - m_t <= resolution) {  // nothing to integrate that t can resolve
                m_t = tStop;
                result.status = AdvanceStatus::StopTime;
                result.time = tStop;
                return result;
            }
            const double scale = timeScaleGuess();
            tout = std::isfinite(scale) ? std::min(stop, m_t + std::max(scale, resolution)) : stop;
            m_firstStep = false;
        }

        double t = m_t;
        const CvodeSession::Status status = m_session->step(tout > m_t ? tout : stop, t);
        if (++steps > m_settings.maxStepsPerAdvance)
            throw SolverError("corrosion.integrator.advance: maxStepsPerAdvance exceeded");
        const std::span<const double> y = m_session->y();
        for (std::size_t k = 0; k < y.size(); ++k) {
            const std::size_t i = m_system[k];
            if (m_state[i] != SlotState::Corroding) continue;  // D frozen (failed, watched)
            if (!std::isfinite(y[k]))
                throw SolverError("corrosion.integrator.advance: non-finite diameter");
            m_d[i] = y[k] - m_offset[k];
        }
        m_t = t;

        if (status == CvodeSession::Status::StopTime) {
            if (m_t >= stop) {
                m_t = tStop;  // exact, even if CVODE rounded
                result.status = AdvanceStatus::StopTime;
                result.time = tStop;
                return result;
            }
            continue;  // a stale stop time from an earlier call: keep going
        }
        if (status == CvodeSession::Status::Step) continue;

        // Root return: collect every root at this instant (CVODE groups simultaneous ones).
        m_session->rootInfo(m_rootsFound);
        prepareModel(y);
        const double logBeta1 = std::log(m_law.beta1);
        for (std::size_t k = 0; k < m_system.size(); ++k) {
            const std::size_t i = m_system[k];
            const int* found = m_rootsFound.data() + kRootsPerBond * k;
            if (found[0] == 0 && found[1] == 0) continue;
            // Which limit the bond's first root was: the lowest at the root, and any within
            // kSimultaneous of it (reached at the same instant, to the root's resolution).
            std::array<int, kLimitsPerBond> r{};
            if (found[0] != 0) {
                const Limits l = limitsOf(k, m_d[i]);
                const double lowest = *std::min_element(l.begin(), l.begin() + kDeactivation);
                for (std::size_t c = 0; c < kDeactivation; ++c)
                    r[c] = l[c] != kHeld && l[c] <= lowest + kSimultaneous ? 1 : 0;
            }
            r[kDeactivation] = found[1];
            if (m_state[i] == SlotState::Watched) {
                if (r[kTension] != 0 || r[kShear] != 0) {
                    const engine::pbond::Stress s = m_model->stress(i, m_d[i]);
                    result.failures.push_back(CorrosionFailure{
                        static_cast<engine::BondIndex>(i), m_t,
                        r[kTension] != 0 ? FailureLimit::Tension : FailureLimit::Shear, m_d[i],
                        s.sigma, s.tau, false});
                    m_spentRate[i] = m_waitRate[i];  // its dummy's rate: y' stays continuous
                    m_state[i] = SlotState::Spent;
                } else if (r[kDeactivation] != 0) {
                    // Activated at sigma_a, where the law's rate is the dummy's: from here its
                    // diameter is y - offset.
                    m_offset[k] = y[k] - m_d[i];
                    m_state[i] = SlotState::Corroding;
                }
                continue;
            }
            if (m_state[i] != SlotState::Corroding) continue;
            const engine::pbond::Stress s = m_model->stress(i, stressEvalDiameter(i, m_d[i]));
            CorrosionFailure f{static_cast<engine::BondIndex>(i),
                               m_t,
                               FailureLimit::Tension,
                               m_d[i],
                               s.sigma,
                               s.tau,
                               true,
                               m_bonds->diameter0[i]};
            if (r[kTension] != 0 || r[kShear] != 0 || r[kImplosion] != 0) {
                f.limit = r[kTension] != 0 ? FailureLimit::Tension
                          : r[kShear] != 0 ? FailureLimit::Shear
                                           : FailureLimit::Implosion;
                result.failures.push_back(f);
                // Keep the rate at failure: y' stays continuous, no CVODE restart needed.
                m_spentRate[i] = rateAt(i, m_d[i], logBeta1);
                m_state[i] = SlotState::Spent;
                continue;
            }
            if (r[kTrigger] != 0) {
                result.triggered.push_back(f.bond);
                m_dRef[i] = m_d[i];  // re-arm: the next trigger is eps below this diameter
            }
            if (r[kDeactivation] != 0) {
                // Fallen below sigma_a: its diameter stays at m_d, its entry moves on at the
                // law's rate at sigma_a, and it waits for the next equilibrium.
                m_state[i] = SlotState::Watched;
                m_deactivated[i] = 1;
            }
        }
        if (!result.failures.empty()) {
            // A spent bond's entry is a dummy from now on (m_d keeps its diameter at failure):
            // its error must not steer the step. Left at absTolFraction x D0 next to a
            // diameter that was just imploded to lambda_imp D0, its weight is so small that the
            // kink in its history at the failure fails CVODE's error test at tight rtol.
            for (std::size_t k = 0; k < m_system.size(); ++k)
                if (m_state[m_system[k]] == SlotState::Spent)
                    m_absTol[k] = m_bonds->diameter0[m_system[k]];
            m_session->setTolerances(m_settings.relTol, m_absTol);
        }
        // No switch changes y' (the dummies' rates above): CVODE keeps its history.
        if (!result.failures.empty()) {
            result.status = AdvanceStatus::Failure;
            result.time = m_t;
            return result;
        }
        if (!result.triggered.empty()) {
            result.status = AdvanceStatus::Reequilibrate;
            result.time = m_t;
            return result;
        }
        // Only deactivations (or a spurious root): continue the integration.
    }
}

}  // namespace agedem::corrosion
