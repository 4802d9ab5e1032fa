#pragma once
/// Single-bond set-ups shared by the corrosion tests.

#include <agedem/corrosion/BondLoadModel.hpp>
#include <agedem/corrosion/CorrosionLaw.hpp>

#include <cstddef>
#include <numbers>

namespace agedem::corrosion::testing {

constexpr double kD0 = 20e-6;      ///< m (half-grain bond diameter)
constexpr double kSigmaC = 750e6;  ///< Pa
constexpr double kTauC = 1e12;     ///< Pa (shear never limits unless a test says so)
constexpr double kKn = 1e15;       ///< Pa/m

inline CorrosionLaw makeLaw(double beta2, double activation = 0.0) {
    return CorrosionLaw{1e-11, beta2, activation, 0.01};
}

/// n identical slots with D0 = kD0, strengths kSigmaC / kTauC, intact.
inline CorrodingBonds makeBonds(std::size_t n, double d0 = kD0, double sigmaC = kSigmaC,
                                double tauC = kTauC) {
    CorrodingBonds b;
    b.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        b.diameter0[i] = d0;
        b.sigmaC[i] = sigmaC;
        b.tauC[i] = tauC;
        b.intact[i] = 1;
    }
    return b;
}

/// Axial force (N) giving stress sigma (Pa) on a bond of diameter d (m).
inline double axialForceFor(double sigma, double d) {
    return sigma * std::numbers::pi * d * d / 4.0;
}
/// Bending moment (N m) giving stress sigma (Pa) on a bond of diameter d (m).
inline double bendingMomentFor(double sigma, double d) {
    return sigma * std::numbers::pi * d * d * d / 32.0;
}

/// One bond carrying a frozen axial force fn (N) and bending moment mb (N m).
inline FrozenLoad singleBondLoad(double fn, double mb = 0.0) {
    FrozenLoad m;
    m.resize(1);
    m.assign(0, fn, 0.0, 0.0, mb);
    return m;
}

}  // namespace agedem::corrosion::testing
