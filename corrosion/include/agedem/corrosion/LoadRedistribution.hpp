#pragma once
/// A load model that predicts where the load shed by corroding bonds goes (docs/physics.md,
/// "Learned redistribution").
///
/// Between two equilibria the frozen-deformation model (BondLoadModel.hpp) lets a shrinking bond
/// shed its load into nowhere: its neighbours do not pick it up until the next relaxation, so
/// they corrode too slowly and the convergence curve is biased low, the more so the larger eps
/// (`agedem compare` shows it against a tight reference). The truth is the linear response of
/// the assembly, which this model learns from the equilibria the clock already computes instead
/// of solving for it:
///
///     sigma_i(t) = sigma_FD,i(D_i) + rhoSigma_i Lambda(t)
///     tau_i(t)   = tau_FD,i(D_i)   + rhoTau_i   Lambda(t)
///     Lambda(t)  = sum_j w_j (1 - (D_j(t)/D_eq,j)^2),   w_j = sigma_eq,j A_eq,j   (N)
///
/// Lambda is the load (N) the corroding bonds have shed since the last equilibrium under frozen
/// deformation (axial stress at frozen deformation does not depend on D, so the force of bond j
/// falls with its area). The sensitivities rho (Pa/N) are secants taken over a learning
/// window of equilibria W -> k:
///
///     rhoSigma_i = (sigma_i^k - sigma_FD,i^W(D_i^k)) / Lambda^W(D^k)
///
/// i.e. the stress each bond gained beyond what frozen deformation predicted, per newton shed
/// (a secant that grew since the previous window is extrapolated: see trendGain).
/// This assumes that the pattern of load transfer persists from one window to the next (the
/// same bonds keep corroding at similar relative rates), which is what makes it a predictor; the
/// re-equilibration trigger still bounds how far it is trusted. A window in which the engine
/// broke a bond mechanically (or the clock broke one by tension or shear) measures a
/// redistribution that is not proportional to Lambda: it is discarded and rho falls back to 0
/// (frozen deformation) until the next window.

#include <agedem/corrosion/BondLoadModel.hpp>

#include <cstddef>
#include <span>

namespace agedem::engine {
class BinaryWriter;
class BinaryReader;
}  // namespace agedem::engine
#include <vector>

namespace agedem::corrosion {

/// Frozen deformation plus the learned redistribution (see the file comment).
class LearnedRedistribution final : public BondLoadModel {
  public:
    FrozenDeformation frozen;        ///< deformation at the last equilibrium
    std::vector<double> diameter;    ///< D_eq, m, at the last equilibrium
    std::vector<double> shedWeight;  ///< w_j = sigma_eq A_eq, N (0 unless j corrodes)
    std::vector<double> rhoSigma;    ///< Pa/N
    std::vector<double> rhoTau;      ///< Pa/N
    /// m/N: servo platen approach per newton shed, learned the same way; the event clock uses
    /// it to predict the convergence at output times between equilibria.
    double rhoPlaten = 0.0;

    void resize(std::size_t n);
    /// Rebuilds the list of bonds with a non-zero shed weight (call after filling shedWeight).
    void indexContributors();

    std::size_t size() const override { return frozen.size(); }
    void prepare(std::span<const double> d) const override;
    bool coupled() const override { return true; }
    engine::pbond::Stress stress(std::size_t i, double d) const override;

    /// Lambda(d), N (d per slot; 0 for a bond that failed since the equilibrium).
    double shedLoad(std::span<const double> d) const;

  private:
    std::vector<std::size_t> m_contributors;
    mutable double m_shed = 0.0;  // Lambda at the point of the current prepare()
};

/// Measures the sensitivities rho over learning windows (see the file comment).
class RedistributionLearner {
  public:
    /// Minimum Lambda (relative to the last learned window's) for a window to be learned from:
    /// shorter windows (an output time right after a trigger) would amplify relaxation noise.
    double minWindowFraction = 0.25;
    /// Extrapolation of a secant r that grew since the last learned window (r_prev):
    /// rho = r min(maxTrend, 1 + trendGain (r/r_prev - 1)). trendGain 0 = none. Without it a
    /// bond that takes load faster and faster (it is losing its own section) is predicted late,
    /// and so is the avalanche it starts.
    double trendGain = 0.5;
    double maxTrend = 2.0;

    /// Starts a window at an equilibrium: snapshot of the deformation, diameters and weights.
    /// platen: the convergence (m) at that equilibrium.
    void startWindow(const FrozenDeformation& frozen, std::span<const double> d,
                     std::span<const double> shedWeight, double platen);
    /// At a later equilibrium: actual stresses (per slot; ignored where !intact) and diameters
    /// (per slot). Writes rho into model and returns true if the window was learned from (and
    /// a new one must be started); returns false (rho untouched) if it is still too short.
    /// brokenInWindow: a non-implosion failure happened since the window started (rho -> 0).
    bool learn(std::span<const engine::pbond::Stress> actual, std::span<const double> d,
               std::span<const std::uint8_t> intact, double platen, bool brokenInWindow,
               LearnedRedistribution& model);
    bool hasWindow() const { return !m_d.empty(); }
    /// The window and the last learned secants, for checkpoints (ClockCheckpoint.cpp).
    void save(engine::BinaryWriter& w) const;
    void load(engine::BinaryReader& r);
    double lastWindowShed() const { return m_lastShed; }

  private:
    FrozenDeformation m_frozen;
    std::vector<double> m_d;
    std::vector<double> m_weight;
    double m_platen = 0.0;
    std::vector<double> m_prevSecantSigma, m_prevSecantTau;  // last learned window's, Pa/N
    double m_lastShed = 0.0;
};

}  // namespace agedem::corrosion
