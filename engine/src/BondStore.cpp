#include <agedem/engine/BondStore.hpp>
#include <agedem/engine/ParticleStore.hpp>

namespace agedem::engine {

BondIndex BondStore::add(ParticleIndex pi, ParticleIndex pj, double rest, double rb, double kn,
                         double ks, double sc, double tc) {
    if (pi == pj) throw ParameterError("bond.particles: a bond needs two distinct particles");
    requirePositive("bond.restLength", rest);
    requirePositive("bond.radius", rb);
    requirePositive("bond.knBar", kn);
    requirePositive("bond.ksBar", ks);
    requirePositive("bond.tensileStrength", sc);
    requirePositive("bond.shearStrength", tc);
    id.push_back(m_nextId++);
    i.push_back(pi);
    j.push_back(pj);
    radius.push_back(rb);
    radius0.push_back(rb);
    knBar.push_back(kn);
    ksBar.push_back(ks);
    sigmaC.push_back(sc);
    tauC.push_back(tc);
    restLength.push_back(rest);
    shear.push_back(Vec3::Zero());
    twist.push_back(0.0);
    bend.push_back(Vec3::Zero());
    normal.push_back(Vec3::UnitZ());
    state.push_back(BondState::Active);
    ++m_activeCount;
    return static_cast<BondIndex>(i.size() - 1);
}

void BondStore::markBroken(BondIndex b) {
    if (state[b] == BondState::Broken) return;
    state[b] = BondState::Broken;
    --m_activeCount;
}

void BondStore::remapParticles(const std::vector<ParticleIndex>& oldToNew) {
    std::size_t out = 0;
    m_activeCount = 0;
    for (std::size_t b = 0; b < size(); ++b) {
        const ParticleIndex ni = oldToNew[i[b]], nj = oldToNew[j[b]];
        if (ni == ParticleStore::kRemoved || nj == ParticleStore::kRemoved) continue;
        id[out] = id[b];
        i[out] = ni;
        j[out] = nj;
        radius[out] = radius[b];
        radius0[out] = radius0[b];
        knBar[out] = knBar[b];
        ksBar[out] = ksBar[b];
        sigmaC[out] = sigmaC[b];
        tauC[out] = tauC[b];
        restLength[out] = restLength[b];
        shear[out] = shear[b];
        twist[out] = twist[b];
        bend[out] = bend[b];
        normal[out] = normal[b];
        state[out] = state[b];
        if (state[out] == BondState::Active) ++m_activeCount;
        ++out;
    }
    for (auto* v : {&radius, &radius0, &knBar, &ksBar, &sigmaC, &tauC, &restLength, &twist})
        v->resize(out);
    id.resize(out);
    i.resize(out);
    j.resize(out);
    shear.resize(out);
    bend.resize(out);
    normal.resize(out);
    state.resize(out);
}

}  // namespace agedem::engine
