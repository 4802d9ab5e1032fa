#pragma once
/// How a bond's peak stresses depend on its diameter D between two equilibria (docs/physics.md,
/// "Event clock"; the stresses of "Bond law").
///
/// The engine relaxes to equilibrium, the clock freezes a per-bond quantity, and the corrosion
/// integrator then evolves D with sigma(D), tau(D) from the frozen quantity until the next
/// failure or re-equilibration trigger. Two bounding choices:
///
/// * FrozenDeformation: the bond's deformation (un, us, twist, bend) is frozen, forces follow the
///   shrinking section. sigma(D) = kn (un + theta_b D/2), tau(D) = ks (us + theta_t D/2)
///   (engine::pbond::stressFromDeformation). The axial stress is D-independent and the bending
///   stress *falls* with D: the load is shed to the neighbours as the bond shrinks (the stiff
///   limit of the surrounding packing).
/// * FrozenLoad: the bond's forces and moments (Fn, |Fs|, |Mt|, |Mb|) are frozen.
///   sigma(D) = 4 Fn/(pi D^2) + 32 |Mb|/(pi D^3), tau(D) = 4 |Fs|/(pi D^2) + 16 |Mt|/(pi D^3)
///   (engine::pbond::stressFromLoads). Stress *rises* as D falls (the soft limit: a dead load).
///
/// Both hold their per-bond data in plain SoA vectors, indexed by engine::BondIndex, so the clock
/// fills them straight from the engine's BondStore after each equilibrium. The static data common
/// to both (reference diameter, strengths, intact flag) live in CorrodingBonds.

#include <agedem/engine/BondStore.hpp>
#include <agedem/engine/ParallelBond.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace agedem::corrosion {

/// Per-bond static data for corrosion, SoA, one entry per bond slot.
struct CorrodingBonds {
    std::vector<double> diameter0;     ///< D at bonding, m (> 0): implosion reference
    std::vector<double> sigmaC;        ///< tensile strength, Pa (> 0)
    std::vector<double> tauC;          ///< shear strength, Pa (> 0)
    std::vector<std::uint8_t> intact;  ///< 1 = bond exists and may corrode; 0 = broken / absent
    /// 1 = a bond below sigma_a whose stress a coupled load model moves: the integrator watches
    /// its strength and activation (optional: empty = none).
    std::vector<std::uint8_t> watch;

    std::size_t size() const { return diameter0.size(); }
    void resize(std::size_t n);
    /// Fills all columns from the engine's bond store (D0 = 2 radius0; intact = Active).
    void assignFrom(const engine::BondStore& bonds);
    /// Current diameters 2 Rb (m) of every slot of the store.
    static std::vector<double> diametersOf(const engine::BondStore& bonds);
};

/// Stress as a function of diameter for every bond (a batch interface: one virtual call per
/// right-hand-side evaluation, the loop inside is tight).
class BondLoadModel {
  public:
    virtual ~BondLoadModel() = default;
    virtual std::size_t size() const = 0;
    /// Called, for coupled() models only, with the trial diameters of every slot (m) before the
    /// stress() calls of one evaluation. The integrator passes a bond that failed inside it at
    /// its diameter at failure (continuity); a caller may pass a broken bond as 0 (fully shed).
    virtual void prepare(std::span<const double> /*d*/) const {}
    /// True if a bond's stress depends on the other bonds' diameters (prepare() matters): only
    /// then can a bond that does not corrode reach a limit between equilibria.
    virtual bool coupled() const { return false; }
    /// sigma (tension-positive) and tau (Pa) of bond i at diameter d (m, > 0).
    virtual engine::pbond::Stress stress(std::size_t i, double d) const = 0;
};

/// Frozen deformation (total formulation): sigma(D) = kn (un + theta_b D/2),
/// tau(D) = ks (us + theta_t D/2) (Potyondy & Cundall 2004 eq. 11-12 with F = k A u, M = k I
/// theta).
class FrozenDeformation final : public BondLoadModel {
  public:
    std::vector<double> knBar;  ///< normal stiffness per area, Pa/m
    std::vector<double> ksBar;  ///< shear stiffness per area, Pa/m
    std::vector<double> un;     ///< normal opening, m (> 0 tension)
    std::vector<double> us;     ///< |shear displacement|, m
    std::vector<double> twist;  ///< |twist rotation|, rad
    std::vector<double> bend;   ///< |bending rotation|, rad

    void resize(std::size_t n);
    /// Sets bond i's frozen deformation and stiffnesses.
    void assign(std::size_t i, const engine::pbond::Deformation& d, double kn, double ks);

    std::size_t size() const override { return un.size(); }
    engine::pbond::Stress stress(std::size_t i, double d) const override {
        return engine::pbond::stressFromDeformation({un[i], us[i], twist[i], bend[i]}, 0.5 * d,
                                                    knBar[i], ksBar[i]);
    }
};

/// Frozen loads: sigma(D) = 4 Fn/(pi D^2) + 32 |Mb|/(pi D^3),
/// tau(D) = 4 |Fs|/(pi D^2) + 16 |Mt|/(pi D^3) (docs/physics.md, "Bond law"; Potyondy &
/// Cundall 2004 Eqs. 11-12).
class FrozenLoad final : public BondLoadModel {
  public:
    std::vector<double> fn;  ///< normal force, N (tension-positive)
    std::vector<double> fs;  ///< |shear force|, N
    std::vector<double> mt;  ///< |twist moment|, N m
    std::vector<double> mb;  ///< |bending moment|, N m

    void resize(std::size_t n);
    void assign(std::size_t i, double normalForce, double shearForce, double twistMoment,
                double bendMoment);
    /// Loads that a bond of radius rb (m) with stiffnesses kn, ks (Pa/m) carries under
    /// deformation d: Fn = kn A un, |Fs| = ks A us, |Mt| = ks J twist, |Mb| = kn I bend.
    void assignFromDeformation(std::size_t i, const engine::pbond::Deformation& d, double rb,
                               double kn, double ks);

    std::size_t size() const override { return fn.size(); }
    engine::pbond::Stress stress(std::size_t i, double d) const override {
        return engine::pbond::stressFromLoads(fn[i], std::abs(fs[i]), std::abs(mt[i]),
                                              std::abs(mb[i]), 0.5 * d);
    }
};

}  // namespace agedem::corrosion
