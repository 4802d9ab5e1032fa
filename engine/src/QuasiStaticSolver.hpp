#pragma once
// Implicit quasi-static equilibrium: Newton iterations on the true residual with a sparse
// Cholesky factor of the tangent stiffness, kept current by low-rank updates and downdates
// (docs/physics.md, "Implicit equilibrium").
#include <agedem/engine/Simulation.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

namespace agedem::engine::detail {

class QuasiStaticSolver {
  public:
    QuasiStaticSolver();
    ~QuasiStaticSolver();
    /// A deep copy, factor included: a cloned simulation continues bit for bit.
    QuasiStaticSolver(const QuasiStaticSolver& other);
    QuasiStaticSolver& operator=(const QuasiStaticSolver&) = delete;

    /// Brings sim to the equilibrium under its current loads, to the criterion of `settings`.
    /// Bonds that reach their strength on the way break and are logged as usual.
    RelaxResult solve(Simulation& sim, const RelaxSettings& settings);
    /// Drops the factor (the set-up changed: particles, walls or the servo).
    void invalidate();

  private:
    struct Cholmod;
    /// What the factor holds for one interaction: its frame when it was factored.
    struct BondRecord {
        double radius = 0.0;  ///< factored bond radius, m (0 = not in the factor)
        Vec3 n, armI, armJ;
    };
    struct ContactRecord {
        Vec3 n, armI, armJ;  ///< armJ unused for wall contacts
        double kn = 0.0, ks = 0.0;
        bool sliding = false;  ///< at the Coulomb limit: no tangential stiffness
    };

    /// The record of wall contact p as it stands now.
    template <class WallData>
    static ContactRecord wallRecord(const WallData& wd, std::size_t p, double r);

    bool factorize(Simulation& sim);
    /// Updates the factor for every interaction whose stiffness changed since it was factored
    /// (broken or shrunken bonds, contacts that closed or opened). False when the factor could
    /// not be kept positive definite (the caller refactors).
    bool synchronise(Simulation& sim);
    void buildDofMap(const Simulation& sim);
    /// Moves a servo platen that touches nothing onto the nearest particle.
    void approachPlaten(Simulation& sim);

    std::unique_ptr<Cholmod> m_cm;
    std::vector<int> m_firstDof;  ///< per particle: first of its 6 dofs, -1 when fixed
    int m_platenDof = -1;         ///< the servo platen's normal displacement, -1 without servo
    int m_dofs = 0;
    std::vector<BondRecord> m_bonds;                        ///< per bond slot
    std::map<std::uint64_t, ContactRecord> m_pairs;         ///< (i << 32 | j) -> factored contact
    std::map<std::uint64_t, ContactRecord> m_wallContacts;  ///< (wall << 32 | p) -> factored
};

}  // namespace agedem::engine::detail
