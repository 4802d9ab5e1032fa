// Tip-loaded cantilever of a bonded particle chain after quasi-static relaxation, against beam
// theory (McGuire & Gallagher 1979, the PFC verification problem; docs/physics.md "bond law").
//
// A chain of N+1 rigid spheres of radius R, spacing s = 2R, clamped at particle 0, is N parallel
// bonds. Bond k (mid-point x_k = (k - 1/2) s) carries the moment F (L - x_k); its rotation is
// M / (kn_bar I) with kn_bar = E / s, so the discrete tip deflection is the midpoint-rule version
// of Euler-Bernoulli's F x^2 (L - x/3) / (2 E I) plus the bonds' shear compliance N F / (ks_bar A).
#include <agedem/engine/Simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace agedem::engine;

namespace {

constexpr double kR = 1e-3, kE = 1e9, kRatio = 2.5;

struct Chain {
    Simulation sim;
    int n;  // bonds
    double s = 2 * kR;
    pbond::Section sec = pbond::section(kR);
    double knBar = kE / (2 * kR), ksBar = kE / (2 * kR) / kRatio;
};

std::unique_ptr<Chain> makeChain(int nBonds) {
    auto c = std::make_unique<Chain>();
    c->n = nBonds;
    for (int k = 0; k <= nBonds; ++k) c->sim.particles().add(Vec3(k * c->s, 0, 0), kR, 1000);
    c->sim.particles().fixed()[0] = 1;
    BondMaterial m;
    m.youngsModulus = kE;
    m.stiffnessRatio = kRatio;
    for (int k = 0; k < nBonds; ++k)
        c->sim.addBond(static_cast<ParticleIndex>(k), static_cast<ParticleIndex>(k + 1), m, 1e20,
                       1e20);
    return c;
}

RelaxResult relaxTight(Simulation& sim) {
    RelaxSettings rs;
    rs.ratio = 1e-6;
    rs.maxCycles = 400000;
    return sim.relax(rs);
}

}  // namespace

TEST(Cantilever, TipForceMatchesDiscreteBeamAndEulerBernoulli) {
    const int n = 6;
    auto c = makeChain(n);
    const double L = n * c->s;
    const double EI = kE * c->sec.inertia;
    const double F = 1e-6 * 3 * EI / (L * L);  // tip deflection ~1e-6 L: linear regime
    c->sim.applyLoad(static_cast<ParticleIndex>(n), Vec3(0, 0, F));
    const auto r = relaxTight(c->sim);
    ASSERT_TRUE(r.converged) << r.message;
    for (int p = 1; p <= n; ++p) {
        const double x = p * c->s;
        double discrete = p * F / (c->ksBar * c->sec.area);  // shear compliance of p bonds
        for (int k = 1; k <= p; ++k) {
            const double xk = (k - 0.5) * c->s;
            discrete += F * (L - xk) / (c->knBar * c->sec.inertia) * (x - xk);
        }
        const double w = c->sim.particles().position()[p].z();
        EXPECT_NEAR(w, discrete, 1e-4 * std::abs(discrete)) << "particle " << p;
    }
    // Euler-Bernoulli at the tip: F L^3 / (3 EI). The chain differs by the midpoint-rule term
    // -F L s^2 / (12 EI) and by shear; with N = 10 that is a few per cent, documented here.
    const double eb = F * L * L * L / (3 * EI);
    const double tip = c->sim.particles().position()[n].z();
    const double shear = n * F / (c->ksBar * c->sec.area);
    EXPECT_NEAR(tip - shear, eb - F * L * c->s * c->s / (12 * EI), 1e-4 * eb);
}

TEST(Cantilever, AxialTipLoad) {
    const int n = 8;
    auto c = makeChain(n);
    const double L = n * c->s;
    const double EA = kE * c->sec.area;
    const double P = 1e-6 * EA;
    c->sim.applyLoad(static_cast<ParticleIndex>(n), Vec3(P, 0, 0));
    const auto r = relaxTight(c->sim);
    ASSERT_TRUE(r.converged) << r.message;
    const double dx = c->sim.particles().position()[n].x() - L;
    EXPECT_NEAR(dx, P * L / EA, 1e-5 * P * L / EA);  // P L / (E A)
}

TEST(Cantilever, TwistTipLoad) {
    const int n = 8;
    auto c = makeChain(n);
    const double L = n * c->s;
    const double G = kE / kRatio;  // ks_bar = kn_bar / kratio -> effective shear modulus E/kratio
    const double GJ = G * c->sec.polar;
    const double T = 1e-6 * GJ / L;
    c->sim.applyLoad(static_cast<ParticleIndex>(n), Vec3::Zero(), Vec3(T, 0, 0));
    const auto r = relaxTight(c->sim);
    ASSERT_TRUE(r.converged) << r.message;
    const double twist = c->sim.bonds()->twist[n - 1];  // relative rotation of the last bond
    double total = 0.0;
    for (int k = 0; k < n; ++k) total += c->sim.bonds()->twist[k];
    EXPECT_NEAR(total, T * L / GJ, 1e-5 * T * L / GJ);  // T x / (G J) at the tip
    EXPECT_NEAR(twist, T * c->s / GJ, 1e-5 * T * c->s / GJ);
}
