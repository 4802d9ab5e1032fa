#pragma once
/// Engine throughput on a bonded, servo-loaded disk like the paper's contact disk (scaled to
/// the requested size), one and two threads in one process: the figures behind `agedem bench`.

#include <agedem/engine/Simulation.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace agedem::scene {

struct BenchSettings {
    std::size_t particles = 20000;  ///< approximate assembly size (>= 1000)
    int repeats = 5;                ///< timed repetitions; medians are reported (>= 1)
    std::uint64_t seed = 1;         ///< packing and bond-strength seed
    /// Also compare the solvers after a failure on a frictionless copy of the disk (equal
    /// physics: a unique equilibrium), next to the frictional one (path dependent).
    bool frictionless = true;
};

/// One failure re-equilibrated to the max-ratio criterion by the implicit solver and by damped
/// global relaxation, from the same equilibrium.
struct BenchAfterFailure {
    engine::RelaxResult implicitSetup;  ///< first implicit solve (factorization)
    double implicitSetupSeconds = 0.0;
    engine::RelaxResult implicit;
    double implicitSeconds = 0.0;
    engine::RelaxResult global;
    double globalSeconds = 0.0;
    /// Damped relaxation with adaptive viscous damping instead of local damping, same criterion.
    engine::RelaxResult viscous;
    double viscousSeconds = 0.0;
    double viscousDifferenceOfMove = 0.0;  ///< |z_viscous - z_global| / platen travel (global)
    double errorOfMove = 0.0;              ///< |z_implicit - z_global| / platen travel (global)
    double errorOfPosition = 0.0;          ///< |z_implicit - z_global| / distance from the base
    /// Frictionless only (a unique equilibrium): each method's platen position against damped
    /// relaxation to 1e-3 of the criterion with a tight servo, over that reference's travel.
    double implicitErrorOfMove = 0.0;
    double globalErrorOfMove = 0.0;
    double viscousErrorOfMove = 0.0;
};

/// One rung of the frozen-exterior ladder of BenchDisturbance: only the particles within
/// `radius` of the broken bond relax (the rest and the platen held), then the whole disk's
/// max ratio is read.
struct BenchLocalRegion {
    double radius = 0.0;  ///< mean diameters
    std::size_t active = 0;
    long cycles = 0;          ///< of the local relaxation to the tolerance
    double wholeRatio = 0.0;  ///< max ratio over every particle afterwards
    std::size_t over = 0;     ///< particles over the tolerance afterwards
};

/// How far one failure disturbs the frictionless disk at a max-ratio tolerance
/// (docs/physics.md, "Local relaxation"): the pre- and post-failure equilibria, both relaxed
/// far below the tolerance, and for every particle the unbalanced load it would carry if it
/// alone were left at its pre-failure position, |K_pp dx_p| (K_pp its translational diagonal
/// stiffness), over the mean interaction force: the reach of the displacement. The ladder is the
/// direct test of a local relaxation (a held block unbalances only its boundary).
struct BenchDisturbance {
    double tolerance = 0.0;  ///< the max ratio the extent is counted at
    std::size_t particles = 0;
    /// Particles over the tolerance.
    std::size_t extent = 0;
    /// The same after removing the share of the platen mode (the response of the intact disk
    /// to a platen shift, scaled to the failure's platen move): what a local solve would still
    /// have to cover if the platen's global response were added to it by superposition.
    std::size_t extentLocal = 0;
    double extentRadius = 0.0;       ///< farthest counted particle from the break, mean diameters
    double extentLocalRadius = 0.0;  ///< the same for extentLocal
    double diskRadius = 0.0;         ///< the disk's radius, mean diameters
    double platenMove = 0.0;         ///< platen travel of the failure, m
    /// Largest ratio (platen mode removed) in shells one mean diameter wide around the break.
    std::vector<double> localProfile;
    std::vector<double> profile;  ///< the same with the platen mode
    /// Growing balls around the break, until one meets the tolerance on the whole disk or
    /// holds every particle.
    std::vector<BenchLocalRegion> ladder;
    double seconds = 0.0;
};

/// Medians at one thread count.
struct BenchThroughput {
    int threads = 1;
    double forceSeconds = 0.0;            ///< one full force evaluation, s
    double cycleSeconds = 0.0;            ///< one full cycle, s
    double bondEvalsPerSecond = 0.0;      ///< active bonds / forceSeconds
    double particleStepsPerSecond = 0.0;  ///< particles / cycleSeconds
};

struct BenchReport {
    std::size_t particles = 0;
    std::size_t bonds = 0;
    double packingSeconds = 0.0;
    std::vector<BenchThroughput> throughput;  ///< one and two threads
    engine::RelaxResult loadApplication;      ///< relaxation from rest (one thread)
    double loadApplicationSeconds = 0.0;
    engine::RelaxResult afterFailure;  ///< re-equilibration after breaking the most loaded bond
    double afterFailureSeconds = 0.0;
    /// The same failure re-equilibrated to the size-independent criterion (max ratio) by the
    /// implicit solver and by damped global relaxation, from the same equilibrium.
    double equilibriumRatio = 0.0;      ///< the max-ratio tolerance of both
    engine::RelaxResult implicitSetup;  ///< first implicit solve (factorization)
    double implicitSetupSeconds = 0.0;
    engine::RelaxResult afterFailureImplicit;
    double afterFailureImplicitSeconds = 0.0;
    engine::RelaxResult afterFailureGlobal;
    double afterFailureGlobalSeconds = 0.0;
    /// The same failure by damped relaxation with adaptive viscous damping.
    engine::RelaxResult afterFailureViscous;
    double afterFailureViscousSeconds = 0.0;
    /// |z_viscous - z_global| of the platen, over the platen travel the failure caused (global)
    double viscousEquilibriumErrorOfMove = 0.0;
    /// |z_implicit - z_global| of the platen, over the platen travel the failure caused (global)
    double equilibriumErrorOfMove = 0.0;
    /// |z_implicit - z_global| over the platen's distance from the base wall
    double equilibriumErrorOfPosition = 0.0;
    /// The same comparison without friction (BenchSettings::frictionless).
    std::optional<BenchAfterFailure> frictionless;
    /// The reach of that failure on the frictionless copy (BenchSettings::frictionless).
    std::optional<BenchDisturbance> disturbance;
};

/// Builds the assembly once per thread count and times it. Throws engine::ParameterError
/// when particles < 1000 or repeats < 1.
BenchReport runBench(const BenchSettings& settings);

}  // namespace agedem::scene
