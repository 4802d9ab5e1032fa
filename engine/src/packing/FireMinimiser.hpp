#pragma once
/// The soft-sphere system the packing generator grows and relaxes (not installed): harmonic
/// repulsion between overlapping spheres and against the domain's soft boundaries, minimised
/// with FIRE under a servo on the common radius scale. Unrelated to Simulation::relax().

#include "PackingDetail.hpp"

#include <agedem/engine/NeighbourGrid.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace agedem::engine::detail {

/// The soft-sphere system being grown and relaxed. Dimensionless FIRE time; particle "mass"
/// proportional to its radius so that every particle has the same contact frequency whatever
/// its size (a density scaling: only the path to the minimum changes, not the minimum).
class FireMinimiser {
  public:
    FireMinimiser(std::vector<Vec3> x, std::vector<double> nominal, std::vector<Boundary> walls,
                  double scale);

    /// Forces for the current state and the aggregate measures of the last evaluation.
    struct Measures {
        double pressure = 0.0;     // sum over pairs of overlap / mean pair radius, per particle
        double ratio = 0.0;        // mean |F_i| / mean contact force (0 without contacts)
        std::size_t contacts = 0;  // overlapping pairs
        double maxPairRel = 0.0;   // max overlap / min(r1, r2)
        double maxWallRel = 0.0;   // max boundary overlap / r
        double sumPairRel = 0.0;   // sum overlap / min(r1, r2) over overlapping pairs
    };

    Measures computeForces();

    /// FIRE minimisation with a radius servo: every iteration the common radius scale grows by
    /// clamp(gain (target - P) / max(contacts per particle, 0.05), -maxRate, maxRate), the
    /// discrete analogue of PFC's radius expansion to a target isotropic stress. A uniform
    /// growth g raises every contact's overlap / mean radius by ~g, so dP/dg ~ contacts per
    /// particle and gain is the fraction of the pressure error corrected per iteration.
    /// Stops when |P - target| < 10 % of target and the force ratio is below ratioTol, or after
    /// maxIter iterations. Returns the last measures.
    Measures minimise(double target, double ratioTol, double gain, double maxRate, long maxIter);

    /// Multiplies every radius by factor (> 0).
    void scaleRadii(double factor);

    /// Smallest common shrink s that brings every overlap to <= b (relative); 0 if none exceeds.
    double unloadShrink(double b) const;

    /// Installed contact stress sum over overlapping pairs, f d n n^T.
    Eigen::Matrix3d stressTensor() const;

    const std::vector<Vec3>& positions() const { return m_x; }
    const std::vector<double>& radii() const { return m_r; }
    double scale() const { return m_scale; }
    long iterations() const { return m_iterations; }
    double dt() const { return m_dt; }
    long rebuilds() const { return m_rebuilds; }

  private:
    // Verlet-list skin, relative to the pair's radii: a pair is listed when its centre distance
    // is below (r1 + r2)(1 + skin).
    static constexpr double kSkin = 0.25;
    // Boundary stiffness relative to a pair of equal spheres: stiffer walls keep boundary
    // overlaps ~4x below pair overlaps, so that the final shrink (which reduces a boundary
    // overlap by s r but a pair overlap by ~2 s r) is set by the pairs.
    static constexpr double kWallStiffness = 4.0;

    void applyScale();
    double maxRelativeMove() const;
    /// A pair absent from the list (distance >= (r1 + r2)(1 + skin) at build) can only touch
    /// once D + g >= skin, with D the largest displacement / radius and g the radius growth
    /// since the build; rebuild before that.
    void maybeRebuild(double maxRelMove);
    void buildPairs();

    std::vector<Vec3> m_x;
    std::vector<double> m_nominal;
    std::vector<Boundary> m_walls;
    double m_scale;
    std::vector<double> m_r;
    std::vector<Vec3> m_v, m_f;
    std::vector<Vec3> m_xRef;
    std::vector<double> m_rRef;
    double m_scaleRef = 1.0;
    std::vector<std::uint32_t> m_pi, m_pj;
    std::vector<std::uint32_t> m_nearWall;
    NeighbourGrid m_grid;
    double m_dt = 0.05;
    long m_iterations = 0;
    long m_rebuilds = 0;
};

}  // namespace agedem::engine::detail
