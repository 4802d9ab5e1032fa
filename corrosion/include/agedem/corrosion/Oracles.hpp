#pragma once
/// Single-bond analytic / quadrature times to failure (docs/physics.md, "Analytic oracles"):
/// test oracles for the event clock and the stepped PSC scheme.
///
/// Derivation (constant axial force F, FrozenLoad with Fn only; paper Eq. 1):
///   sigma = 4F/(pi D^2); failure where sigma = sigma_c, i.e. at D_f = sqrt(4F/(pi sigma_c)).
///   With x = D/D_f, sigma/sigma_c = 1/x^2 and dD/dt = -beta1 exp(beta2/x^2), hence
///   dt = -(D_f/beta1) exp(-beta2/x^2) dx and, from x0 = D0/D_f = sqrt(sigma_c/sigma_0) down to 1,
///       t_f = (D_f/beta1) Integral_1^x0 exp(-beta2/x^2) dx.
///   The minus sign in the integrand comes from 1/rate: the table of docs/physics.md,
///   "Analytic oracles" is the dimensionless integral with exp(-beta2/x^2) (OracleTableTest).
/// Constant bending moment M (Fn = 0): sigma = 32M/(pi D^3), D_f = (32M/(pi sigma_c))^(1/3),
///   x0 = (sigma_c/sigma_0)^(1/3), integrand exp(-beta2/x^3).
/// If implosion (D = lambda_imp D0) comes before the strength is met (D_f < lambda_imp D0), the
/// lower limit becomes lambda_imp D0 / D_f. Below sigma_a nothing corrodes: +inf.
///
/// All integrals are evaluated scaled by the integrand's maximum (at the upper limit) and
/// combined in log space, so beta2 = 100 (integrands ~1e-44) never underflows or overflows.

#include <agedem/corrosion/CorrosionLaw.hpp>

namespace agedem::corrosion::oracle {

/// Constant stress sigma (Pa): implosion after D0 (1 - lambda_imp) / rate (docs/physics.md,
/// "Analytic oracles"). 0 when sigma >= sigma_c (immediate failure), +inf below sigma_a.
double constantStressTimeToFailure(const CorrosionLaw& law, double d0, double sigma, double sigmaC);

/// log of Integral_a^b exp(-beta2 / x^p) dx (dimensionless), 1 <= a <= b; -inf if a == b.
double logPowerIntegral(double beta2, double p, double a, double b);

/// Dimensionless axial-force integral of docs/physics.md, "Analytic oracles":
/// Integral_1^x0 exp(-beta2/x^2) dx with x0 = sqrt(sigma_c/sigma_0); stressRatio =
/// sigma_0/sigma_c in (0, 1].
double axialForceIntegral(double beta2, double stressRatio);
/// Bending analogue: Integral_1^x0 exp(-beta2/x^3) dx, x0 = cbrt(sigma_c/sigma_0).
double bendingMomentIntegral(double beta2, double stressRatio);

/// Constant axial tensile force (N, > 0) on a bond of initial diameter d0 (m).
double axialForceTimeToFailure(const CorrosionLaw& law, double d0, double force, double sigmaC);
/// Constant bending moment |Mb| (N m, > 0) on a bond of initial diameter d0 (m).
double bendingMomentTimeToFailure(const CorrosionLaw& law, double d0, double moment, double sigmaC);

/// General frozen load (Fn >= 0, |Fs|, |Mt|, |Mb|; N, N m): time (s) for a bond of current
/// diameter d (m) and initial diameter d0 (m) to reach sigma_c, tau_c (Pa) or implosion, by
/// bisection for the limit diameter and adaptive Gauss-Kronrod quadrature of dD / rate(D).
double frozenLoadTimeToFailure(const CorrosionLaw& law, double d, double d0, double sigmaC,
                               double tauC, double fn, double fs, double mt, double mb);

}  // namespace agedem::corrosion::oracle
