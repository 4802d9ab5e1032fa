/// Verlet neighbour lists of the contact effects: candidate pairs within a skin, rebuilt when
/// anything has moved more than half the skin; and the reach of the model those lists serve.

#include "Effects.hpp"

#include <agedem/engine/NeighbourGrid.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>

namespace agedem::engine::detail {

void rebuildNeighbours(State& st, const ParticleStore& ps) {
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    st.refPosition = pos;
    st.reach.dirty = true;
    ++st.neighbourRebuilds;
    for (auto& w : st.walls) w.refPoint = w.wall.point;
    if (!st.contactMaterial || pos.empty()) return;
    const double rmax = *std::max_element(rad.begin(), rad.end());
    NeighbourGrid grid;
    grid.build(pos, 2.0 * rmax + st.skin);
    std::vector<std::pair<ParticleIndex, ParticleIndex>> pairs;
    pairs.reserve(pos.size() * 8);
    grid.forEachCandidatePair([&](std::uint32_t i, std::uint32_t j) {
        const double cut = rad[i] + rad[j] + st.skin;
        if ((pos[j] - pos[i]).squaredNorm() < cut * cut) pairs.emplace_back(i, j);
    });
    std::sort(pairs.begin(), pairs.end());
    std::vector<ParticleIndex> ni(pairs.size()), nj(pairs.size());
    std::vector<Vec3> nshear(pairs.size(), Vec3::Zero());
    std::size_t o = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        ni[k] = pairs[k].first;
        nj[k] = pairs[k].second;
        while (o < st.pairI.size() && std::make_pair(st.pairI[o], st.pairJ[o]) < pairs[k]) ++o;
        if (o < st.pairI.size() && st.pairI[o] == ni[k] && st.pairJ[o] == nj[k])
            nshear[k] = st.pairShear[o];
    }
    st.pairI = std::move(ni);
    st.pairJ = std::move(nj);
    st.pairShear = std::move(nshear);
    const std::size_t m = st.pairI.size();
    st.pairForceJ.assign(m, Vec3::Zero());
    st.pairTorqueI.assign(m, Vec3::Zero());
    st.pairTorqueJ.assign(m, Vec3::Zero());
    st.pairNormal.assign(m, 0.0);
    st.pairIncidence.build(
        pos.size(), m, [&](std::size_t k) { return st.pairI[k]; },
        [&](std::size_t k) { return st.pairJ[k]; });
}

bool verletSkinExceeded(const State& st, const ParticleStore& ps) {
    if (!st.contactMaterial && st.walls.empty()) return false;
    const auto& pos = ps.position();
    double maxMove2 = 0.0;
    for (std::size_t p = 0; p < pos.size(); ++p)
        maxMove2 = std::max(maxMove2, (pos[p] - st.refPosition[p]).squaredNorm());
    for (const auto& wd : st.walls)
        maxMove2 = std::max(maxMove2, (wd.wall.point - wd.refPoint).squaredNorm());
    return 4.0 * maxMove2 > st.skin * st.skin;
}

void updateModelReach(State& st, const ParticleStore& ps, const BondStore* bonds) {
    st.reach = State::Reach{};
    st.reach.dirty = false;
    const std::size_t n = ps.size();
    if (n == 0 || st.refPosition.size() != n) return;
    std::vector<std::uint8_t> held(ps.fixed().begin(), ps.fixed().end());
    if (bonds)
        for (std::size_t b = 0; b < bonds->size(); ++b)
            if (bonds->isActive(static_cast<BondIndex>(b)))
                held[bonds->i[b]] = held[bonds->j[b]] = 1;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t p = 0; p < n; ++p) {
        if (!held[p]) continue;
        lo = lo.cwiseMin(st.refPosition[p]);
        hi = hi.cwiseMax(st.refPosition[p]);
    }
    if (!(lo.x() <= hi.x())) return;  // nothing bonded or fixed: no particle is out of reach
    // Reach: a particle within 2 rmax + skin of a listed position can touch that particle
    // before the next rebuild; wider than any contact the lists can hold.
    const auto& rad = ps.radius();
    const double margin = 2.0 * *std::max_element(rad.begin(), rad.end()) + st.skin;
    st.reach.lo = lo - Vec3::Constant(margin);
    st.reach.hi = hi + Vec3::Constant(margin);
}

}  // namespace agedem::engine::detail
