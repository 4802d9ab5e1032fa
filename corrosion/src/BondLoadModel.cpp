#include <agedem/corrosion/BondLoadModel.hpp>

namespace agedem::corrosion {

void CorrodingBonds::resize(std::size_t n) {
    diameter0.resize(n, 0.0);
    sigmaC.resize(n, 0.0);
    tauC.resize(n, 0.0);
    intact.resize(n, 0);
}

void CorrodingBonds::assignFrom(const engine::BondStore& bonds) {
    const std::size_t n = bonds.size();
    resize(n);
    for (std::size_t b = 0; b < n; ++b) {
        diameter0[b] = 2.0 * bonds.radius0[b];
        sigmaC[b] = bonds.sigmaC[b];
        tauC[b] = bonds.tauC[b];
        intact[b] = bonds.state[b] == engine::BondState::Active ? 1 : 0;
    }
}

std::vector<double> CorrodingBonds::diametersOf(const engine::BondStore& bonds) {
    std::vector<double> d(bonds.size());
    for (std::size_t b = 0; b < d.size(); ++b) d[b] = 2.0 * bonds.radius[b];
    return d;
}

void FrozenDeformation::resize(std::size_t n) {
    knBar.resize(n, 0.0);
    ksBar.resize(n, 0.0);
    un.resize(n, 0.0);
    us.resize(n, 0.0);
    twist.resize(n, 0.0);
    bend.resize(n, 0.0);
}

void FrozenDeformation::assign(std::size_t i, const engine::pbond::Deformation& d, double kn,
                               double ks) {
    knBar[i] = kn;
    ksBar[i] = ks;
    un[i] = d.un;
    us[i] = d.us;
    twist[i] = d.twist;
    bend[i] = d.bend;
}

void FrozenLoad::resize(std::size_t n) {
    fn.resize(n, 0.0);
    fs.resize(n, 0.0);
    mt.resize(n, 0.0);
    mb.resize(n, 0.0);
}

void FrozenLoad::assign(std::size_t i, double normalForce, double shearForce, double twistMoment,
                        double bendMoment) {
    fn[i] = normalForce;
    fs[i] = shearForce;
    mt[i] = twistMoment;
    mb[i] = bendMoment;
}

void FrozenLoad::assignFromDeformation(std::size_t i, const engine::pbond::Deformation& d,
                                       double rb, double kn, double ks) {
    const engine::pbond::Section s = engine::pbond::section(rb);
    assign(i, kn * s.area * d.un, ks * s.area * d.us, ks * s.polar * d.twist,
           kn * s.inertia * d.bend);
}

}  // namespace agedem::corrosion
