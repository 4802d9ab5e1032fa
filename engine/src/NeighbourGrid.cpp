#include <agedem/engine/NeighbourGrid.hpp>

#include <algorithm>
#include <cmath>

namespace agedem::engine {

void NeighbourGrid::build(const std::vector<Vec3>& points, double cellSize) {
    requirePositive("neighbourGrid.cellSize", cellSize);
    Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
    if (!points.empty()) {
        lo = hi = points[0];
        for (const Vec3& p : points) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
    // Cap the number of cells near 4 x points so that sparse, spread-out sets stay cheap.
    const double cap = 4.0 * static_cast<double>(std::max<std::size_t>(points.size(), 1)) + 27.0;
    double size = cellSize;
    for (;;) {
        double cells = 1.0;
        for (int d = 0; d < 3; ++d) cells *= std::floor((hi[d] - lo[d]) / size) + 1.0;
        if (cells <= cap) break;
        size *= 1.25;
    }
    m_cellSize = size;
    m_origin = lo;
    for (int d = 0; d < 3; ++d)
        m_dims[d] = static_cast<int>(std::floor((hi[d] - lo[d]) / size)) + 1;
    const std::size_t nCells =
        static_cast<std::size_t>(m_dims[0]) * static_cast<std::size_t>(m_dims[1]) * m_dims[2];
    m_cellStart.assign(nCells + 1, 0);
    std::vector<std::uint32_t> cellOfPoint(points.size());
    for (std::size_t p = 0; p < points.size(); ++p) {
        int cx, cy, cz;
        cellOf(points[p], cx, cy, cz);
        const std::size_t c =
            static_cast<std::size_t>(cx) +
            static_cast<std::size_t>(m_dims[0]) *
                (static_cast<std::size_t>(cy) + static_cast<std::size_t>(m_dims[1]) * cz);
        cellOfPoint[p] = static_cast<std::uint32_t>(c);
        ++m_cellStart[c + 1];
    }
    for (std::size_t c = 0; c < nCells; ++c) m_cellStart[c + 1] += m_cellStart[c];
    m_sorted.assign(points.size(), 0);
    std::vector<std::uint32_t> fill(m_cellStart.begin(), m_cellStart.end() - 1);
    for (std::size_t p = 0; p < points.size(); ++p)
        m_sorted[fill[cellOfPoint[p]]++] = static_cast<std::uint32_t>(p);
}

void NeighbourGrid::cellOf(const Vec3& x, int& cx, int& cy, int& cz) const {
    int* out[3] = {&cx, &cy, &cz};
    for (int d = 0; d < 3; ++d) {
        const double f = std::floor((x[d] - m_origin[d]) / m_cellSize);
        *out[d] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(m_dims[d] - 1)));
    }
}

}  // namespace agedem::engine
