#pragma once
/// Potyondy-Cundall parallel bonds, structure of arrays.
///
/// Formulation: *total deformation* in a frame that rotates with the bond axis. The normal
/// opening is exact (current centre distance minus the rest length at bonding); the shear
/// displacement, twist and bending rotations are accumulated incrementally and kept in the
/// bond plane. Forces are stiffness(current radius) x deformation, so a change of bond radius
/// (stress corrosion) keeps force and geometry consistent automatically: Fn, Fs scale with
/// A ~ D^2 and Mt, Mb with I ~ D^4, exactly the rescaling of Itasca's PSC (docs/physics.md "PSC
/// step control").
///
/// Sign conventions: un > 0 is opening (tension); Fn = kn_bar A un is tension-positive;
/// the peak normal stress sigma is tension-positive and drives stress corrosion.

#include <agedem/engine/Types.hpp>

#include <vector>

namespace agedem::engine {

namespace detail {
struct StateIo;  // checkpoint serialization (engine/src/Serialization.cpp)
}

enum class BondState : std::uint8_t { Active = 0, Broken = 1 };

/// Stiffness and size of a new bond (strengths are per bond, see StrengthDistribution). Stiffness
/// from modulus (PFC5 convention): kn_bar = E_bar / L, L = R1 + R2, ks_bar = kn_bar / kratio.
struct BondMaterial {
    double youngsModulus = 70e9;    ///< E_bar, Pa (> 0)
    double stiffnessRatio = 2.5;    ///< kn_bar / ks_bar (> 0)
    double radiusMultiplier = 1.0;  ///< lambda: Rb = lambda min(R1, R2) (> 0)
};

class BondStore {
  public:
    /// Adds an active bond between particles i and j with the given geometry and strengths.
    /// @param restLength centre distance at bonding, m (> 0)
    /// @param radius bond radius Rb, m (> 0)
    /// @param knBar normal stiffness per unit area, Pa/m (> 0)
    /// @param ksBar shear stiffness per unit area, Pa/m (> 0)
    /// @param sigmaC tensile strength, Pa (> 0); @param tauC shear strength, Pa (> 0)
    BondIndex add(ParticleIndex i, ParticleIndex j, double restLength, double radius, double knBar,
                  double ksBar, double sigmaC, double tauC);

    std::size_t size() const { return i.size(); }
    std::size_t activeCount() const { return m_activeCount; }

    /// Marks a bond broken: it carries no load from now on. The storage slot stays (stable
    /// indices during a run); broken bonds are skipped by every loop.
    void markBroken(BondIndex b);
    bool isActive(BondIndex b) const { return state[b] == BondState::Active; }

    // SoA columns.
    std::vector<BondId> id;
    std::vector<ParticleIndex> i, j;
    std::vector<double> radius;      ///< Rb, m (current; shrinks by stress corrosion)
    std::vector<double> radius0;     ///< Rb at bonding, m
    std::vector<double> knBar;       ///< Pa/m
    std::vector<double> ksBar;       ///< Pa/m
    std::vector<double> sigmaC;      ///< tensile strength, Pa
    std::vector<double> tauC;        ///< shear strength, Pa
    std::vector<double> restLength;  ///< m
    std::vector<Vec3> shear;         ///< accumulated shear displacement us (j relative to i), m
    std::vector<double> twist;       ///< accumulated twist rotation about n (j rel. to i), rad
    std::vector<Vec3> bend;          ///< accumulated bending rotation (j rel. to i), rad
    std::vector<BondState> state;

  private:
    friend struct detail::StateIo;
    std::size_t m_activeCount = 0;
    BondId m_nextId = 0;
};

}  // namespace agedem::engine
