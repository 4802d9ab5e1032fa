#pragma once
/// Uniform cell grid for neighbour search (counting sort of particles into cells).
/// Suited to polydisperse assemblies when the cell size is the largest interaction range:
/// with a radius ratio of 3 a cell holds at most ~27 of the smallest particles.

#include <agedem/engine/Types.hpp>

#include <vector>

namespace agedem::engine {

class NeighbourGrid {
  public:
    /// Bins the points into cubic cells of edge cellSize (m, > 0). The grid covers the points'
    /// bounding box; the cell count is capped near 4 x the point count (cells grow if needed).
    void build(const std::vector<Vec3>& points, double cellSize);

    /// Calls f(i, j) once for every unordered pair i < j in the same or adjacent cells.
    /// The caller filters by distance. Pairs come grouped by i in increasing order of i's cell.
    template <class F>
    void forEachCandidatePair(F&& f) const {
        for (std::size_t c = 0; c + 1 < m_cellStart.size(); ++c) {
            const int cx = static_cast<int>(c % m_dims[0]);
            const int cy = static_cast<int>((c / m_dims[0]) % m_dims[1]);
            const int cz = static_cast<int>(c / (static_cast<std::size_t>(m_dims[0]) * m_dims[1]));
            for (std::uint32_t a = m_cellStart[c]; a < m_cellStart[c + 1]; ++a) {
                const std::uint32_t i = m_sorted[a];
                forEachInNeighbourhood(cx, cy, cz, [&](std::uint32_t j) {
                    if (j > i) f(i, j);
                });
            }
        }
    }

    /// Calls f(j) for every point in the cells around x (x need not be one of the points).
    template <class F>
    void forEachNear(const Vec3& x, F&& f) const {
        int cx, cy, cz;
        cellOf(x, cx, cy, cz);
        forEachInNeighbourhood(cx, cy, cz, f);
    }

    double cellSize() const { return m_cellSize; }

  private:
    template <class F>
    void forEachInNeighbourhood(int cx, int cy, int cz, F&& f) const {
        for (int dz = -1; dz <= 1; ++dz) {
            const int z = cz + dz;
            if (z < 0 || z >= m_dims[2]) continue;
            for (int dy = -1; dy <= 1; ++dy) {
                const int y = cy + dy;
                if (y < 0 || y >= m_dims[1]) continue;
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = cx + dx;
                    if (xx < 0 || xx >= m_dims[0]) continue;
                    const std::size_t c =
                        static_cast<std::size_t>(xx) +
                        static_cast<std::size_t>(m_dims[0]) *
                            (static_cast<std::size_t>(y) + static_cast<std::size_t>(m_dims[1]) * z);
                    for (std::uint32_t a = m_cellStart[c]; a < m_cellStart[c + 1]; ++a)
                        f(m_sorted[a]);
                }
            }
        }
    }
    void cellOf(const Vec3& x, int& cx, int& cy, int& cz) const;

    Vec3 m_origin = Vec3::Zero();
    double m_cellSize = 1.0;
    int m_dims[3] = {1, 1, 1};
    std::vector<std::uint32_t> m_cellStart;  // CSR offsets, size cells + 1
    std::vector<std::uint32_t> m_sorted;     // point indices grouped by cell
};

}  // namespace agedem::engine
