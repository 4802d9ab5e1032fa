#pragma once
/// Private state of a Simulation and the geometry shared by its effects (not installed).
///
/// Every effect is a few free functions over detail::State, declared in Effects.hpp and
/// defined in one translation unit under effects/; Simulation.cpp owns set-up and the order
/// of one cycle.

#include <agedem/engine/BondStore.hpp>
#include <agedem/engine/ParticleStore.hpp>
#include <agedem/engine/Simulation.hpp>
#include <agedem/engine/Wall.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

namespace agedem::engine::detail {

class QuasiStaticSolver;

/// Below this many items a loop runs on one thread (thread start-up would dominate).
inline constexpr std::size_t kParallelThreshold = 4096;

/// Keeps a vector in the plane normal to n, preserving its length (small-rotation update of a
/// history vector when the contact plane rotates, as in PFC's incremental shear update).
inline Vec3 rotateIntoPlane(const Vec3& v, const Vec3& n) {
    const double len2 = v.squaredNorm();
    if (len2 == 0.0) return v;
    Vec3 p = v - n * n.dot(v);
    const double p2 = p.squaredNorm();
    if (p2 == 0.0) return Vec3::Zero();
    return p * std::sqrt(len2 / p2);
}

/// Geometry of a bond between centres xi and xj: the contact point is mid-way across the gap
/// between the two surfaces, on the axis (shared by the force and the deformation passes).
struct BondFrame {
    Vec3 d;       // xj - xi, m
    double dist;  // |d|, m
    Vec3 nrm;     // unit axis i -> j
    Vec3 armI;    // centre of i -> contact point, m
    Vec3 armJ;    // centre of j -> contact point, m
};
inline BondFrame bondFrame(const Vec3& xi, const Vec3& xj, double ri, double rj) {
    BondFrame f;
    f.d = xj - xi;
    f.dist = f.d.norm();
    f.nrm = f.d / f.dist;
    const double ci = ri + 0.5 * (f.dist - ri - rj);
    f.armI = ci * f.nrm;
    f.armJ = f.armI - f.d;
    return f;
}

/// Geometry of a particle-particle contact: overlap > 0 when touching; the contact point is
/// in the middle of the overlap. The frame vectors are only set when touching.
struct ContactFrame {
    double overlap;  // m (<= 0: not touching)
    Vec3 d, nrm, armI, armJ;
};
inline ContactFrame contactFrame(const Vec3& xi, const Vec3& xj, double ri, double rj) {
    ContactFrame f;
    f.d = xj - xi;
    const double dist = f.d.norm();
    f.overlap = ri + rj - dist;
    if (f.overlap <= 0.0) return f;
    f.nrm = f.d / dist;
    f.armI = (ri - 0.5 * f.overlap) * f.nrm;
    f.armJ = f.armI - f.d;
    return f;
}

/// Normal stiffness of the linear contact law (PFC5 `linear`, docs/physics.md "contact law").
struct Kernels {
    /// Ball-ball: A = pi min(R)^2, L = R1 + R2, kn = E A / L.
    static double pairKn(const ContactMaterial& m, double ri, double rj) {
        const double rmin = std::min(ri, rj);
        return m.youngsModulus * std::numbers::pi * rmin * rmin / (ri + rj);
    }
    /// Ball-wall: A = pi R^2, L = R, kn = E pi R.
    static double wallKn(const ContactMaterial& m, double r) {
        return m.youngsModulus * std::numbers::pi * r;
    }
};

/// CSR incidence list: for every particle, the interactions it takes part in, with a flag
/// telling whether it is the second (j) partner. Gathering through it is what makes the
/// per-particle force sums independent of the thread count.
struct Incidence {
    std::vector<std::uint32_t> start;    // size n + 1
    std::vector<std::uint32_t> entries;  // (interaction << 1) | isJ
    std::vector<std::uint32_t> slot;     // entry of interaction k's i at 2k, of its j at 2k + 1

    template <class GetI, class GetJ>
    void build(std::size_t nParticles, std::size_t nItems, GetI gi, GetJ gj) {
        start.assign(nParticles + 1, 0);
        for (std::size_t k = 0; k < nItems; ++k) {
            ++start[gi(k) + 1];
            ++start[gj(k) + 1];
        }
        for (std::size_t p = 0; p < nParticles; ++p) start[p + 1] += start[p];
        entries.resize(start[nParticles]);
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < nItems; ++k) {
            entries[fill[gi(k)]++] = static_cast<std::uint32_t>(k << 1);
            entries[fill[gj(k)]++] = static_cast<std::uint32_t>((k << 1) | 1u);
        }
        indexSlots();
    }

    /// Fills slot from entries (also for a list read back from a checkpoint).
    void indexSlots() {
        slot.assign(entries.size(), 0);
        for (std::size_t e = 0; e < entries.size(); ++e)
            slot[entries[e]] = static_cast<std::uint32_t>(e);
    }
};

/// What one interaction applies to one of its particles: a list of these in incidence order
/// is summed front to back for each particle, with no lookup per interaction.
struct IncidentLoad {
    Vec3 force = Vec3::Zero();   // N
    Vec3 torque = Vec3::Zero();  // N m
};

/// Stores interaction k's loads in incidence order: on j the force fj and torque tj, on i the
/// reaction -fj and torque ti. Adding -fj is the same IEEE operation as subtracting fj, so the
/// sum on i is bit for bit that of subtracting the force on j.
inline void storeIncidentLoads(const Incidence& inc, std::vector<IncidentLoad>& loads,
                               std::size_t k, const Vec3& fj, const Vec3& ti, const Vec3& tj) {
    IncidentLoad& onI = loads[inc.slot[2 * k]];
    onI.force = -fj;
    onI.torque = ti;
    IncidentLoad& onJ = loads[inc.slot[2 * k + 1]];
    onJ.force = fj;
    onJ.torque = tj;
}

/// Interaction k's force on its j, as stored by storeIncidentLoads.
inline const Vec3& forceOnJ(const Incidence& inc, const std::vector<IncidentLoad>& loads,
                            std::size_t k) {
    return loads[inc.slot[2 * k + 1]].force;
}

inline void clearIncidentLoads(const Incidence& inc, std::vector<IncidentLoad>& loads,
                               std::size_t k) {
    loads[inc.slot[2 * k]] = IncidentLoad{};
    loads[inc.slot[2 * k + 1]] = IncidentLoad{};
}

/// Adds to each particle the loads of its incident interactions (stored in incidence order by
/// storeIncidentLoads), front to back, so that the sums do not depend on the thread count.
/// Every entry is added, also one of an interaction that carries nothing: its slot holds +0.0
/// (or -0.0 for the reaction), and adding either leaves a sum exactly as it is unless the sum
/// is -0.0, which a sum that starts at +0.0 and only adds can never be. A test per entry (does
/// this pair touch?) would be a branch whose outcome follows the packing; on the paper's rough
/// disks it cost more than the reads it saved (docs/throughput.md, "Adding the zeros"). The sums
/// accumulate in locals over raw views: the compiler would otherwise reload the list after each
/// store into the force vector.
inline void addIncidentLoads(const Incidence& inc, const std::vector<IncidentLoad>& loads,
                             int threads, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
    const std::size_t n = force.size();
    const std::uint32_t* const start = inc.start.data();
    const IncidentLoad* const l = loads.data();
    Vec3* const f = force.data();
    Vec3* const t = torque.data();
#pragma omp parallel for schedule(static) num_threads(threads) if (n > kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) {
        Vec3 fp = f[p], tp = t[p];
        for (std::uint32_t e = start[p]; e < start[p + 1]; ++e) {
            fp += l[e].force;
            tp += l[e].torque;
        }
        f[p] = fp;
        t[p] = tp;
    }
}

/// Everything a Simulation holds besides its particle store, bond store and settings. Plain
/// data: the effects read and write it directly, and copying it copies the run (clone()).
/// Owns the implicit solver of a simulation (created on first use) and deep-copies it with the
/// simulation, so that a clone continues bit for bit.
struct SolverSlot {
    std::unique_ptr<QuasiStaticSolver> solver;
    SolverSlot();
    ~SolverSlot();
    SolverSlot(const SolverSlot& other);
    SolverSlot& operator=(const SolverSlot&) = delete;
};

struct State {
    bool setUp = false;
    double dt = 1.0;
    int threads = 1;

    // Bonds (allocated only when the simulation has a bond store).
    std::vector<BondIndex> activeBonds;
    bool activeBondsDirty = true;
    std::vector<IncidentLoad> bondLoads;  // per bond incidence entry (forceOnJ: per bond)
    // Implicit solves break bonds only at equilibrium: while set, bonds over strength keep
    // carrying load and are only flagged in bondFail (pendingFailures counts them).
    bool deferFailures = false;
    std::size_t pendingFailures = 0;
    std::vector<std::uint8_t> bondFail;  // 0 ok, 1 tension, 2 shear
    Incidence bondIncidence;
    std::size_t bondIncidenceSize = 0;

    // Particle-particle contacts (only when enabled).
    std::optional<ContactMaterial> contactMaterial;
    std::vector<ParticleIndex> pairI, pairJ;  // candidate pairs, sorted by (i, j)
    std::vector<Vec3> pairShear;              // shear force on j, N (history)
    std::vector<IncidentLoad> pairLoads;      // per pair incidence entry (forceOnJ: per pair)
    std::vector<double> pairNormal;           // normal force, N (0 = not touching)
    Incidence pairIncidence;
    std::vector<Vec3> refPosition;      // positions at the last list build
    std::size_t neighbourRebuilds = 0;  // list builds so far (a cost counter, not state)
    // The box within which a particle can touch the body of the model (the reference positions
    // of its fixed particles and load-carrying bonded clusters, grown by a contact reach),
    // recomputed whenever a rebuild or a broken bond may have changed it. Saved, because which
    // clusters carry a load is read from the forces at the time it was computed.
    // Fragments: the bonded clusters outside the body (docs/physics.md, "Damping and density
    // scaling"), member lists in CSR form, members of fragment f at
    // fragmentMembers[fragmentStart[f] .. fragmentStart[f + 1]).
    struct Reach {
        Vec3 lo = Vec3::Constant(1.0), hi = Vec3::Constant(-1.0);  // empty: lo > hi
        std::vector<std::uint32_t> fragmentStart;
        std::vector<ParticleIndex> fragmentMembers;
        bool dirty = true;
    } reach;
    double skin = 0.0;

    // Walls.
    struct WallData {
        Wall wall;
        ContactMaterial material;
        Vec3 refPoint = Vec3::Zero();   // position at the last neighbour build
        Vec3 refNormal = Vec3::Zero();  // normal at the last neighbour build
        // The particles that can touch the wall before the next build: within the skin of it
        // at the last build (ascending; the wall's candidate list, as the candidate pairs are
        // the contacts'). The others have zero shear and normal force until then.
        std::vector<ParticleIndex> candidates;
        std::vector<Vec3> shear;          // per particle shear force, N (history)
        std::vector<double> normalForce;  // per particle normal force, N
        double force = 0.0;               // summed normal force, N
        double stiffness = 0.0;           // summed kn of touching contacts, N/m
        double reachStiffness = 0.0;      // summed kn of particles within reach, N/m
    };
    std::vector<WallData> walls;

    std::optional<ServoSettings> servo;
    Vec3 gravity = Vec3::Zero();
    bool hasGravity = false;
    struct AppliedLoad {
        ParticleIndex p;
        Vec3 force, torque;
    };
    std::vector<AppliedLoad> loads;

    // Lateral pressure on a cylinder side (only when enabled; carriers chosen at setup()).
    std::optional<LateralPressure> lateral;
    std::vector<ParticleIndex> lateralCarrier;
    std::vector<double> lateralCarrierMagnitude;  // N per carrier (towards the axis)
    double lateralArea = 0.0;                     // m^2, summed

    // FIRE (only with Damping::Fire; reset at the start of every relaxation). Bitzek et al.
    // 2006's recommended start of the mixing.
    static constexpr double kFireMixingStart = 0.1;
    struct Fire {
        double mixing = kFireMixingStart;  // alpha: weight of the force direction in the velocity
        long downhillSteps = 0;            // consecutive steps with F . v > 0
    } fire;
    // Adaptive viscous damping (only with Damping::AdaptiveViscous; reset at the start of every
    // relaxation): the forces of the previous step and the damping rate in use.
    struct Viscous {
        std::vector<Vec3> force, torque;  // at the previous step (empty: none yet)
        double rate = 0.0;                // c, 1/s (pseudo-time): F_d = -c m v
    } viscous;

    // Integration.
    std::vector<double> invMass, invInertia;  // scaled (or physical) inverses; 0 = fixed
    std::vector<double> unbalanced;           // |F| per particle at the last evaluation
    bool forcesCurrent = false;

    SolverSlot implicit;  // empty unless a relaxation asked for the implicit method
};

}  // namespace agedem::engine::detail
