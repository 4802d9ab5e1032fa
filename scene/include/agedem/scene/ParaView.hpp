#pragma once
/// ParaView output: VTK XML unstructured grids (.vtu, ASCII) written directly, and .pvd
/// collections that let ParaView animate a series of them (docs/outputs.md, "ParaView").
///
/// Every write is atomic (writeAtomically); the functions throw std::runtime_error when they
/// cannot write and std::invalid_argument for inconsistent arguments, and never print.

#include <agedem/engine/Simulation.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace agedem::scene {

/// Code of a bond's `cause` cell value in bonds.vtu for an active bond.
inline constexpr int kCauseActive = -1;
/// Code of a broken bond whose failure is not in the simulation's failure log (only a bond store
/// edited by hand gets there: every engine break logs its failure).
inline constexpr int kCauseUnknown = -2;

/// Particles as VTK_VERTEX cells, one point per particle centre (m). Point data: `radius` (m),
/// `displacement` (m, current minus reference position; zero when `referencePositions` is
/// empty), `id` (the stable particle id). `referencePositions` is empty or holds one position (m)
/// per particle in storage order.
void writeParticlesVtu(const engine::Simulation& sim,
                       const std::vector<engine::Vec3>& referencePositions,
                       const std::filesystem::path& path);

/// Every bond, broken ones included, as a VTK_LINE between its particles' centres (the points
/// are all particle centres, m, in storage order). Cell data: `diameter_ratio` (current over
/// initial bond radius), `state` (0 active, 1 broken), `cause` (kCauseActive, else the
/// engine::FailureCause integer of the bond's logged failure), `bond_id` (stable bond id),
/// `normal_force` (N, tension-positive, 0 for a broken bond). No bonds enabled = no cells.
void writeBondsVtu(const engine::Simulation& sim, const std::filesystem::path& path);

/// The touching contacts of the last force evaluation (Simulation::contactRecords) as VTK_LINE
/// cells, each with its own two points (m): particle-particle from centre to centre,
/// particle-wall from the centre to the contact point. Cell data: `normal_force` (N,
/// compressive-positive), `wall` (wall index, -1 for a particle pair), `shear_force` (N, 3
/// components).
void writeContactsVtu(const engine::Simulation& sim, const std::filesystem::path& path);

/// A ParaView collection (.pvd): a time series of data files ParaView opens as one animated
/// source. One collection per kind of file (particles, bonds, contacts).
class PvdCollection {
  public:
    struct Entry {
        double time;       ///< s
        std::string file;  ///< as written into the collection (relative to the .pvd's directory)
    };

    /// Appends a data file at physical time `time` (s, finite). `file` is best relative to the
    /// directory of the .pvd so the output directory can move. Entries are written in the order
    /// added; ParaView shows the last of several files sharing a time.
    void add(double time, const std::string& file);
    /// Writes the collection to `path` atomically.
    void write(const std::filesystem::path& path) const;
    const std::vector<Entry>& entries() const { return m_entries; }

  private:
    std::vector<Entry> m_entries;
};

/// Snapshots of a run for ParaView in one directory: each write() adds particles_NNNN.vtu,
/// bonds_NNNN.vtu and contacts_NNNN.vtu (NNNN the snapshot number from 0) at the simulation's
/// physical time and rewrites particles.pvd, bonds.pvd and contacts.pvd, so an interrupted run
/// still leaves a consistent series.
class ParaViewSeries {
  public:
    /// @param dir output directory (created when absent)
    /// @param referencePositions as for writeParticlesVtu (m; empty = zero displacement)
    ParaViewSeries(std::filesystem::path dir, std::vector<engine::Vec3> referencePositions);
    void write(const engine::Simulation& sim);
    std::size_t count() const { return m_count; }

  private:
    std::filesystem::path m_dir;
    std::vector<engine::Vec3> m_reference;
    PvdCollection m_particles, m_bonds, m_contacts;
    std::size_t m_count = 0;
};

}  // namespace agedem::scene
