#include <agedem/engine/BondStore.hpp>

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
    state.push_back(BondState::Active);
    ++m_activeCount;
    return static_cast<BondIndex>(i.size() - 1);
}

void BondStore::markBroken(BondIndex b) {
    if (state[b] == BondState::Broken) return;
    state[b] = BondState::Broken;
    --m_activeCount;
}

}  // namespace agedem::engine
