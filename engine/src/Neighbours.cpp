/// Verlet neighbour lists of the contact effects: candidate pairs within a skin, rebuilt when
/// anything has moved more than half the skin; and the reach of the model those lists serve.

#include "Effects.hpp"

#include <agedem/engine/NeighbourGrid.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>

namespace agedem::engine::detail {

void rebuildNeighbours(State& st, const ParticleStore& ps) {
    const auto& pos = ps.position();
    const auto& rad = ps.radius();
    st.refPosition = pos;
    st.reach.dirty = true;
    ++st.neighbourRebuilds;
    for (auto& w : st.walls) {
        w.refPoint = w.wall.point;
        w.refNormal = w.wall.normal;
        rebuildWallCandidates(w, pos, rad, st.skin);
    }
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
    st.pairNormal.assign(m, 0.0);
    st.pairIncidence.build(
        pos.size(), m, [&](std::size_t k) { return st.pairI[k]; },
        [&](std::size_t k) { return st.pairJ[k]; });
    st.pairLoads.assign(st.pairIncidence.entries.size(), IncidentLoad{});
}

bool verletSkinExceeded(const State& st, const ParticleStore& ps) {
    if (!st.contactMaterial && st.walls.empty()) return false;
    const auto& pos = ps.position();
    const std::size_t n = pos.size();
    const int nt = st.threads;
    double maxMove2 = 0.0;  // a maximum: the same whatever the threads' split
#pragma omp parallel for num_threads(nt) if (n > kParallelThreshold) reduction(max : maxMove2)
    for (std::size_t p = 0; p < n; ++p)
        maxMove2 = std::max(maxMove2, (pos[p] - st.refPosition[p]).squaredNorm());
    for (const auto& wd : st.walls) {
        if (wd.wall.normal != wd.refNormal) return true;  // the candidate list assumed the old one
        maxMove2 = std::max(maxMove2, (wd.wall.point - wd.refPoint).squaredNorm());
    }
    return 4.0 * maxMove2 > st.skin * st.skin;
}

namespace {

/// Root of p in a union-find forest, halving the path on the way.
std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t p) {
    while (parent[p] != p) {
        parent[p] = parent[parent[p]];
        p = parent[p];
    }
    return p;
}

}  // namespace

bool carriesNoNetLoad(const ParticleStore& ps, std::span<const ParticleIndex> members) {
    // The bond forces between members cancel pair by pair; what the per-particle sums leave of
    // them is rounding, a few units in the last place of the largest force summed.
    constexpr double kRoundingTolerance = 1e-12;
    const auto& force = ps.force();
    Vec3 net = Vec3::Zero();
    double scale = 0.0;
    for (const ParticleIndex p : members) {
        net += force[p];
        scale += force[p].lpNorm<Eigen::Infinity>();
    }
    return net.lpNorm<Eigen::Infinity>() <= kRoundingTolerance * scale;
}

void updateModelReach(State& st, const ParticleStore& ps, const BondStore* bonds) {
    st.reach = State::Reach{};
    st.reach.dirty = false;
    const std::size_t n = ps.size();
    if (n == 0 || st.refPosition.size() != n) return;
    // Bonded clusters (connected components of the active bonds); a root's parent is itself.
    std::vector<std::uint32_t> parent(n);
    for (std::uint32_t p = 0; p < n; ++p) parent[p] = p;
    std::vector<std::uint8_t> bonded(n, 0);
    if (bonds)
        for (std::size_t b = 0; b < bonds->size(); ++b)
            if (bonds->isActive(static_cast<BondIndex>(b))) {
                const std::uint32_t i = bonds->i[b], j = bonds->j[b];
                bonded[i] = bonded[j] = 1;
                const std::uint32_t ri = findRoot(parent, i), rj = findRoot(parent, j);
                if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);  // root: lowest index
            }
    // Members of each cluster in ascending order, clusters in the order of their lowest member.
    std::vector<std::uint32_t> clusterOf(n, 0), start;
    std::vector<std::uint32_t> rootSlot(n, UINT32_MAX);
    std::vector<std::uint32_t> count;
    for (std::uint32_t p = 0; p < n; ++p) {
        if (!bonded[p]) continue;
        const std::uint32_t r = findRoot(parent, p);
        if (rootSlot[r] == UINT32_MAX) {
            rootSlot[r] = static_cast<std::uint32_t>(count.size());
            count.push_back(0);
        }
        clusterOf[p] = rootSlot[r];
        ++count[rootSlot[r]];
    }
    const std::size_t clusters = count.size();
    start.assign(clusters + 1, 0);
    for (std::size_t c = 0; c < clusters; ++c) start[c + 1] = start[c] + count[c];
    std::vector<ParticleIndex> members(start.back());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t p = 0; p < n; ++p)
        if (bonded[p]) members[fill[clusterOf[p]]++] = p;
    auto membersOf = [&](std::size_t c) {
        return std::span<const ParticleIndex>(members.data() + start[c], count[c]);
    };
    // The body: the largest cluster (the first of equal ones), every cluster with a fixed
    // member and every one that something outside it loads. A cluster with no net load is a
    // fragment (docs/physics.md, "Damping and density scaling", "A fragment out of reach
    // stops").
    std::size_t largest = 0;
    for (std::size_t c = 1; c < clusters; ++c)
        if (count[c] > count[largest]) largest = c;
    std::vector<std::uint8_t> held(ps.fixed().begin(), ps.fixed().end());
    st.reach.fragmentStart.push_back(0);
    for (std::size_t c = 0; c < clusters; ++c) {
        const auto m = membersOf(c);
        const bool anchored =
            std::any_of(m.begin(), m.end(), [&](ParticleIndex p) { return held[p] != 0; });
        if (c == largest || anchored || !carriesNoNetLoad(ps, m)) {
            for (const ParticleIndex p : m) held[p] = 1;
            continue;
        }
        st.reach.fragmentMembers.insert(st.reach.fragmentMembers.end(), m.begin(), m.end());
        st.reach.fragmentStart.push_back(
            static_cast<std::uint32_t>(st.reach.fragmentMembers.size()));
    }
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t p = 0; p < n; ++p) {
        if (!held[p]) continue;
        lo = lo.cwiseMin(st.refPosition[p]);
        hi = hi.cwiseMax(st.refPosition[p]);
    }
    // Nothing bonded or fixed: no particle is out of reach (and, with no cluster, no fragment).
    if (!(lo.x() <= hi.x())) return;
    // Reach: a particle within 2 rmax + skin of a listed position can touch that particle
    // before the next rebuild; wider than any contact the lists can hold.
    const auto& rad = ps.radius();
    const double margin = 2.0 * *std::max_element(rad.begin(), rad.end()) + st.skin;
    st.reach.lo = lo - Vec3::Constant(margin);
    st.reach.hi = hi + Vec3::Constant(margin);
}

}  // namespace agedem::engine::detail
