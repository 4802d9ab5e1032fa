#pragma once
/// Stress-corrosion law of the bond diameter (paper Eq. 1; docs/physics.md, "Corrosion law";
/// Potyondy 2007):
///
///     dD/dt = 0                                   sigma <  sigma_a
///     dD/dt = -beta1 exp(beta2 sigma / sigma_c)    sigma_a <= sigma < sigma_c
///     immediate failure                           sigma >= sigma_c
///
/// D = 2 Rb is the bond diameter (m), sigma the tension-positive peak rim stress
/// (engine::pbond, axial + bending), sigma_c the bond's own tensile strength. A bond whose radius
/// falls below implosionFraction x its initial radius breaks ("implosion", psc.fis).
///
/// Rates are evaluated in log space: log|dD/dt| = log beta1 + beta2 sigma/sigma_c never
/// overflows, and every time estimate is exp(log D - log rate), clamped to [0, +inf], never NaN.

#include <agedem/engine/Types.hpp>

namespace agedem::corrosion {

struct CorrosionLaw {
    double beta1 = 1e-12;             ///< rate prefactor, m/s (> 0)
    double beta2 = 20.0;              ///< stress sensitivity, dimensionless (>= 0)
    double activationStress = 0.0;    ///< sigma_a, Pa (finite; tension-positive; >= 0 unless
                                      ///< allowNegativeActivation)
    double implosionFraction = 0.01;  ///< lambda_imp, dimensionless, in (0, 1) (psc.fis: 0.01)
    /// sigma_a < 0 corrodes bonds in compression; accepted only when asked for explicitly
    /// (docs/physics.md, "Corrosion law").
    bool allowNegativeActivation = false;

    /// Throws engine::ParameterError naming the offending parameter, e.g.
    /// "corrosion.beta1: must be > 0, got -1".
    void validate() const;

    /// True when the law corrodes a bond at stress sigma (Pa): sigma >= sigma_a.
    bool isActive(double sigma) const { return sigma >= activationStress; }

    /// |dD/dt| in m/s (paper Eq. 1). 0 below sigma_a. At and above sigma_c the smooth
    /// extension beta1 exp(beta2 sigma/sigma_c) is returned (the caller decides failure); the
    /// result saturates at the largest finite double instead of overflowing.
    double rate(double sigma, double sigmaC) const;

    /// log |dD/dt| (log of m/s) for an *active* bond, without the activation test:
    /// log beta1 + beta2 sigma/sigma_c. Finite for every finite input.
    double logRate(double sigma, double sigmaC) const;

    /// Time (s) to remove the diameter decrement deltaD (m) at the constant rate of stress sigma:
    /// exp(log deltaD - logRate), +inf below sigma_a, 0 for deltaD <= 0. Never NaN.
    double timeToShrink(double deltaD, double sigma, double sigmaC) const;
};

/// exp(x) clamped to [0, max double]: exp of a log-space quantity that must stay finite.
double clampedExp(double x);

}  // namespace agedem::corrosion
