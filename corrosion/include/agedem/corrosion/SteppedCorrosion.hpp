#pragma once
/// The time-stepped reference scheme of Itasca's PSC (psc.fis; docs/physics.md, "PSC step
/// control"), as pure functions over SoA arrays so the stepped clock can call them on the
/// engine's BondStore columns (radius, radius0, sigmaC, tauC, state) and the stresses of the
/// last equilibrium.
///
///   corrode every active bond over dt at constant stress (forward Euler in Rb):
///       gamma = beta1 exp(beta2 sigma/sigma_c)          (= |dD/dt|, m/s)
///       beta  = (Rb - gamma dt/2) / Rb,   Rb <- beta Rb
///   (PSC then rescales incremental forces Fn, Fs by beta^2 and Mt, Mb by beta^4; with the
///   engine's total formulation that follows automatically from the new radius.)
///
///   automatic step: after a break, dt = 1/4 of the smallest time to failure of any bond with
///   its forces frozen, found by bisection on the radius at which a strength (or implosion) is
///   met and the *current* rate (PSC's estimate; it overestimates, hence the 1/4), then doubled
///   every 4 substeps until the next break (the doubling is the clock's business).

#include <agedem/corrosion/BondLoadModel.hpp>
#include <agedem/corrosion/CorrosionLaw.hpp>
#include <agedem/engine/Types.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace agedem::corrosion {

struct CorrosionStepOutcome {
    std::size_t corroded = 0;                 ///< bonds whose radius was reduced
    std::vector<engine::BondIndex> imploded;  ///< radius fell below lambda_imp radius0: break them
};

/// One PSC corrosion step of dt (s) at constant stress (docs/physics.md, "PSC step control").
/// For each bond with intact[b] != 0 and sigma[b] >= sigma_a: radius[b] <- beta radius[b]
/// (clamped at 0), and beta[b] is written when `beta` is non-empty (1 for untouched bonds).
/// radius, radius0 in m, sigma and sigmaC in Pa (sigma tension-positive). The caller breaks the
/// imploded bonds.
CorrosionStepOutcome stepCorrosion(const CorrosionLaw& law, double dt, std::span<double> radius,
                                   std::span<const double> radius0, std::span<const double> sigma,
                                   std::span<const double> sigmaC,
                                   std::span<const std::uint8_t> intact,
                                   std::span<double> beta = {});

/// PSC time-to-failure estimate (s) of one bond with frozen loads (Fn tension-positive, N;
/// |Fs| N; |Mt|, |Mb| N m): bisection for the radius r* in [lambda_imp radius0, radius] at which
/// sigma = sigma_c or tau = tau_c (r* = lambda_imp radius0 if neither is met first), then
/// (radius - r*) / (gamma/2) with gamma at the current stress. 0 if a limit is already met,
/// +inf if the bond does not corrode.
double pscTimeToFailureEstimate(const CorrosionLaw& law, double radius, double radius0,
                                double sigmaC, double tauC, double fn, double fs, double mt,
                                double mb);

/// PSC automatic step (s): fraction (1/4 in psc.fis) of the smallest estimate over the intact
/// bonds; +inf if no bond corrodes. loads holds each bond's frozen loads.
double pscAutomaticStep(const CorrosionLaw& law, std::span<const double> radius,
                        std::span<const double> radius0, std::span<const double> sigmaC,
                        std::span<const double> tauC, std::span<const std::uint8_t> intact,
                        const FrozenLoad& loads, double fraction = 0.25);

}  // namespace agedem::corrosion
