// The stepped clock: Itasca PSC's scheme (psc.fis) as docs/physics.md, "PSC step control"
// describes it. Each step: read the equilibrium stresses, choose dt (fixed, or PSC's automatic
// estimate and doubling), corrode every active bond over dt at those stresses, break what
// imploded or is over strength at the new radius, advance t, relax.
#include "ClockCommon.hpp"

#include <agedem/corrosion/CvodeSession.hpp>

#include <spdlog/spdlog.h>
#include <agedem/corrosion/SteppedCorrosion.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace agedem::corrosion::detail {

namespace {

class SteppedClock {
  public:
    explicit SteppedClock(ClockRun& run)
        : m_run(run),
          m_sim(run.sim),
          m_st(run.settings.stepped),
          m_stepRelax(run.settings.relax),
          m_dtBase(m_st.fixedStep),
          m_t(run.sim.time()) {
        if (m_st.relaxBlock > 0) {  // psc.fis: cycle a block, then test the ratio
            m_stepRelax.checkInterval = m_st.relaxBlock;
            m_stepRelax.minCycles = m_st.relaxBlock;
        }
        if (const ClockResumeState* r = run.resume) {
            m_needEstimate = r->needEstimate;
            m_dtBase = r->dtBase;
            m_substeps = r->substeps;
        }
    }

    void run() {
        for (;;) {
            // Clean point between two steps (docs/checkpoints.md, "Clock state"): everything
            // below is recomputed from the simulation except PSC's automatic-step state.
            if (m_run.cleanPoint([&](ClockResumeState& s) {
                    s.needEstimate = m_needEstimate;
                    s.dtBase = m_dtBase;
                    s.substeps = m_substeps;
                }))
                return;
            if (!readEquilibrium()) {
                m_run.finishQuiescent("quiescent: no bond has sigma >= sigma_a");
                return;
            }
            if (m_t >= m_run.settings.endTime) {
                m_run.report.completed = true;
                m_run.report.message = "reached endTime";
                return;
            }
            if (m_st.automatic) updateAutomaticStep();
            // Hit output times (and endTime) exactly; clipping does not touch dtBase.
            const double target = m_run.nextTarget();
            const double dt = std::min(m_dtBase, target - m_t);
            const bool clipped = dt >= target - m_t;
            const std::size_t failuresBefore = m_sim.failures().size();

            const CorrosionStepOutcome out = corrode(dt);
            m_t = clipped ? target : m_t + dt;
            m_sim.setTime(m_t);
            breakImploded(out.imploded);
            breakOverStrength();
            if (!m_run.relax(m_stepRelax)) return;
            if (m_sim.failures().size() != failuresBefore) m_needEstimate = true;
            if (clipped) m_run.recordIfOutput(m_t);
        }
    }

  private:
    /// The stresses of the current equilibrium, held for the whole step (PSC corrodes at
    /// constant stress); true if any intact bond is at or above sigma_a.
    bool readEquilibrium() {
        const engine::BondStore& bs = *m_sim.bonds();
        const std::size_t n = bs.size();
        m_sigma.assign(n, 0.0);
        m_intact.assign(n, 0);
        bool anyCorroding = false;
        for (std::size_t i = 0; i < n; ++i) {
            const auto b = static_cast<engine::BondIndex>(i);
            if (!bs.isActive(b)) continue;
            m_intact[i] = 1;
            m_sigma[i] = m_sim.bondStress(b).sigma;
            anyCorroding = anyCorroding || m_run.law.isActive(m_sigma[i]);
        }
        return anyCorroding;
    }

    /// PSC automatic step: a fresh estimate after every break, else doubling every
    /// doublingInterval substeps.
    void updateAutomaticStep() {
        if (m_needEstimate) {
            estimateStep();
        } else if (m_substeps > 0 && m_substeps % m_st.doublingInterval == 0) {
            m_dtBase *= 2.0;
        }
    }

    /// dtBase = autoFraction x the smallest time to failure with the current loads frozen.
    void estimateStep() {
        const engine::BondStore& bs = *m_sim.bonds();
        const std::size_t n = bs.size();
        m_loads.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const auto b = static_cast<engine::BondIndex>(i);
            const engine::pbond::Deformation d =
                m_intact[i] ? m_sim.bondDeformation(b) : engine::pbond::Deformation{0, 0, 0, 0};
            m_loads.assignFromDeformation(i, d, bs.radius[i], bs.knBar[i], bs.ksBar[i]);
        }
        const double endTime = m_run.settings.endTime;
        m_dtBase = pscAutomaticStep(m_run.law, bs.radius, bs.radius0, bs.sigmaC, bs.tauC, m_intact,
                                    m_loads, m_st.autoFraction);
        // Guards: +inf (nothing would fail) -> go to the next target; 0 (a limit met within
        // rounding) -> a tiny step, the relaxation breaks the bond.
        if (!std::isfinite(m_dtBase)) m_dtBase = endTime;
        if (!(m_dtBase > 0.0)) m_dtBase = 1e-12 * endTime;
        m_substeps = 0;
        m_needEstimate = false;
    }

    /// One PSC corrosion step of dt at the equilibrium stresses; writes the new radii.
    CorrosionStepOutcome corrode(double dt) {
        const engine::BondStore& bs = *m_sim.bonds();
        m_radius = bs.radius;
        CorrosionStepOutcome out =
            stepCorrosion(m_run.law, dt, m_radius, bs.radius0, m_sigma, bs.sigmaC, m_intact);
        ++m_run.report.steps;
        ++m_substeps;
        for (std::size_t i = 0; i < m_radius.size(); ++i)
            // Imploded bonds (radius clamped at 0) are broken below, not resized.
            if (m_intact[i] && m_radius[i] > 0.0 && m_radius[i] != bs.radius[i])
                m_sim.setBondRadius(static_cast<engine::BondIndex>(i), m_radius[i]);
        return out;
    }

    void breakImploded(const std::vector<engine::BondIndex>& imploded) {
        for (const engine::BondIndex b : imploded)
            if (m_sim.bonds()->isActive(b)) {
                m_sim.breakBond(b, engine::FailureCause::Implosion);
                logger()->debug("clock: t = {} s: bond {} imploded", m_t, b);
            }
    }

    /// Corrosion failures: strength met at the new radius before any motion (Clock.hpp:
    /// with the total formulation this rarely fires; most show up in the relaxation).
    void breakOverStrength() {
        const engine::BondStore& bs = *m_sim.bonds();
        for (std::size_t i = 0; i < bs.size(); ++i) {
            const auto b = static_cast<engine::BondIndex>(i);
            if (!m_sim.bonds()->isActive(b)) continue;
            const engine::pbond::Stress s = m_sim.bondStress(b);
            if (s.sigma >= bs.sigmaC[i] || s.tau >= bs.tauC[i]) {
                const engine::FailureCause cause = engine::strengthFailureCause(
                    s.sigma < bs.sigmaC[i], bs.radius[i], bs.radius0[i]);
                m_sim.breakBond(b, cause);
                logger()->debug("clock: t = {} s: bond {} failed at strength ({})", m_t, b,
                                engine::toString(cause));
            }
        }
    }

    ClockRun& m_run;
    engine::Simulation& m_sim;
    const SteppedClockSettings& m_st;
    engine::RelaxSettings m_stepRelax;  // the relaxation after each step
    std::vector<double> m_sigma, m_radius;
    std::vector<std::uint8_t> m_intact;
    FrozenLoad m_loads;
    // psc.fis: the automatic step is estimated after every break; the first step has no
    // earlier estimate, so it is estimated at the load-application equilibrium too.
    bool m_needEstimate = true;
    double m_dtBase;
    long m_substeps = 0;  // since the last estimate
    double m_t;           // s
};

}  // namespace

void runSteppedClock(ClockRun& run) {
    SteppedClock(run).run();
}

}  // namespace agedem::corrosion::detail
