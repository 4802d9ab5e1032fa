#include "QuasiStaticSolver.hpp"

#include "Log.hpp"
#include "SimulationState.hpp"

#include <dlfcn.h>
#include <suitesparse/cholmod.h>
#include <Eigen/SparseCore>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

namespace agedem::engine::detail {

namespace {

/// One term k v v^T of an interaction's stiffness: v is sparse over at most 13 dofs (two
/// particles and the platen). Building the stiffness from such terms serves both the assembly
/// and the low-rank updates of the factor (an update by sqrt(k) v).
struct Mode {
    double k = 0.0;
    int nnz = 0;
    std::array<int, 13> dof{};
    std::array<double, 13> val{};
    void add(int d, const Vec3& v) {
        if (d < 0) return;
        for (int a = 0; a < 3; ++a) {
            dof[nnz] = d + a;
            val[nnz] = v[a];
            ++nnz;
        }
    }
    void addScalar(int d, double v) {
        if (d < 0) return;
        dof[nnz] = d;
        val[nnz] = v;
        ++nnz;
    }
};

/// Two unit vectors completing n to a right-handed orthonormal basis (any choice gives the same
/// k (I - n n^T)).
void tangents(const Vec3& n, Vec3& t1, Vec3& t2) {
    const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
    t1 = n.cross(a).normalized();
    t2 = n.cross(t1);
}

/// Relative displacement of the contact point of j against i along e, per unit generalized
/// displacement (u_i, theta_i, u_j, theta_j): du = u_j + theta_j x a_j - u_i - theta_i x a_i
/// (the same kinematics as the deformation increments).
Mode twoBodyTranslation(int di, int dj, const Vec3& e, const Vec3& armI, const Vec3& armJ,
                        double k) {
    Mode m;
    m.k = k;
    if (di >= 0) {
        m.add(di, -e);
        m.add(di + 3, e.cross(armI));
    }
    if (dj >= 0) {
        m.add(dj, e);
        m.add(dj + 3, armJ.cross(e));
    }
    return m;
}

/// Relative rotation of j against i about e (twist and bending of a bond).
Mode twoBodyRotation(int di, int dj, const Vec3& e, double k) {
    Mode m;
    m.k = k;
    if (di >= 0) m.add(di + 3, -e);
    if (dj >= 0) m.add(dj + 3, e);
    return m;
}

/// Displacement of a particle's contact point against a wall along e; the servo platen moves
/// along its normal nw by its own dof.
Mode wallTranslation(int dp, int dw, const Vec3& e, const Vec3& arm, const Vec3& nw, double k) {
    Mode m;
    m.k = k;
    if (dp >= 0) {
        m.add(dp, e);
        m.add(dp + 3, arm.cross(e));
    }
    m.addScalar(dw, -nw.dot(e));
    return m;
}

/// Parallel bond stiffness in its frame (Potyondy & Cundall 2004; docs/physics.md, "Bond law"):
/// axial kn A, shear ks A (two directions), twist ks J, bending kn I (two directions).
void bondModes(int di, int dj, const Vec3& n, const Vec3& armI, const Vec3& armJ, double rb,
               double knBar, double ksBar, std::vector<Mode>& out) {
    const auto sec = pbond::section(rb);
    Vec3 t1, t2;
    tangents(n, t1, t2);
    const double kA = knBar * sec.area, sA = ksBar * sec.area;
    const double kI = knBar * sec.inertia, sJ = ksBar * sec.polar;
    out.push_back(twoBodyTranslation(di, dj, n, armI, armJ, kA));
    out.push_back(twoBodyTranslation(di, dj, t1, armI, armJ, sA));
    out.push_back(twoBodyTranslation(di, dj, t2, armI, armJ, sA));
    out.push_back(twoBodyRotation(di, dj, n, sJ));
    out.push_back(twoBodyRotation(di, dj, t1, kI));
    out.push_back(twoBodyRotation(di, dj, t2, kI));
}

/// A linear contact (docs/physics.md, "Contact law"): kn along the normal, ks across it while
/// it sticks; a sliding contact's tangential force is held at mu Fn, so it adds no tangential
/// stiffness.
template <class Rec>
void pairModes(int di, int dj, const Rec& c, std::vector<Mode>& out) {
    out.push_back(twoBodyTranslation(di, dj, c.n, c.armI, c.armJ, c.kn));
    if (c.sliding) return;
    Vec3 t1, t2;
    tangents(c.n, t1, t2);
    out.push_back(twoBodyTranslation(di, dj, t1, c.armI, c.armJ, c.ks));
    out.push_back(twoBodyTranslation(di, dj, t2, c.armI, c.armJ, c.ks));
}

template <class Rec>
void wallModes(int dp, int dw, const Rec& c, std::vector<Mode>& out) {
    out.push_back(wallTranslation(dp, dw, c.n, c.armI, c.n, c.kn));
    if (c.sliding) return;
    Vec3 t1, t2;
    tangents(c.n, t1, t2);
    out.push_back(wallTranslation(dp, dw, t1, c.armI, c.n, c.ks));
    out.push_back(wallTranslation(dp, dw, t2, c.armI, c.n, c.ks));
}

/// True when a tangential force sits at its Coulomb limit (the increments cap it there).
bool atCoulombLimit(const Vec3& shear, double friction, double normalForce) {
    return shear.norm() >= (1.0 - 1e-9) * friction * normalForce;
}

std::uint64_t key(std::uint64_t a, std::uint64_t b) {
    return (a << 32) | b;
}

/// A bond's stiffness falls as its area (radius^2) and bending inertia (radius^4) shrink: once
/// the area fell below this fraction of the factored one, the factor is downdated to the
/// current radius. Smaller changes only slow the Newton iteration a little.
constexpr double kBondRefreshAreaFraction = 0.9;
/// An interaction whose axis turned by more than about a degree since it was factored is
/// refactored locally (downdate the old modes, update the current ones), so the factor follows
/// the geometry without a global refactorization.
constexpr double kFrameRefreshCosine = 0.9998;
/// Rank updates walk the elimination tree once per mode, through the dense top separators, a
/// factorization sweeps it once for all: past this many modes per degree of freedom a fresh
/// factorization is the cheaper way to bring the factor up to date (after a damped fallback, a
/// load application, or corrosion that thinned every bond; the crossover is measured on the
/// paper-scale half-grain and bench disk in docs/throughput.md, "Implicit equilibrium on the
/// half-grain").
constexpr double kMaxUpdateModesPerDof = 0.01;
/// ... but a few modes are always updated: on a small model a factorization is cheap anyway,
/// and an event's own modes (a bond, the contacts around it) must not refactor it.
constexpr double kMinUpdateModes = 64.0;
/// Newton iterations (each one solve and one force evaluation) before giving up on the implicit
/// solve and finishing with damped relaxation.
constexpr int kMaxNewtonIterations = 40;
/// Relative diagonal shift that keeps mechanisms (a particle held only by frictionless or
/// rolling contacts) from making the stiffness singular.
constexpr double kRegularisation = 1e-6;

}  // namespace

SolverSlot::SolverSlot() = default;
SolverSlot::~SolverSlot() = default;
SolverSlot::SolverSlot(const SolverSlot& other)
    : solver(other.solver ? std::make_unique<QuasiStaticSolver>(*other.solver) : nullptr) {}

template <class WallData>
QuasiStaticSolver::ContactRecord QuasiStaticSolver::wallRecord(const WallData& wd, std::size_t p,
                                                               double r) {
    const double kn = Kernels::wallKn(wd.material, r);
    return {wd.wall.normal,
            -r * wd.wall.normal,
            Vec3::Zero(),
            kn,
            kn / wd.material.stiffnessRatio,
            atCoulombLimit(wd.shear[p], wd.material.friction, wd.normalForce[p])};
}

namespace {

/// The BLAS that CHOLMOD's supernodal factorization calls may split its dense kernels over
/// threads, and how it splits them changes the rounding, so the implicit solver's results would
/// depend on the machine's core count; two processes' BLAS threads also crowd each other's
/// cores. With one BLAS thread the results depend on nothing but the state, as the damped
/// relaxation's fixed-order sums do (ARCHITECTURE.md, "Execution model"). OpenBLAS is looked up
/// at run time: another BLAS is left as it is.
void useOneBlasThread() {
    void* symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    if (!symbol) return;
    void (*setThreads)(int) = nullptr;
    static_assert(sizeof(setThreads) == sizeof(symbol));
    std::memcpy(&setThreads, &symbol, sizeof(symbol));
    setThreads(1);
}

}  // namespace

struct QuasiStaticSolver::Cholmod {
    cholmod_common c{};
    cholmod_factor* L = nullptr;
    std::vector<int> pinv;  ///< original dof -> row of the permuted factor

    Cholmod() {
        useOneBlasThread();
        cholmod_start(&c);
        // Factor supernodally (dense blocks, fast), then keep the simplicial LDL' that
        // cholmod_updown modifies in place.
        c.supernodal = CHOLMOD_SUPERNODAL;
        c.final_asis = 0;
        c.final_super = 0;
        c.final_ll = 0;
        c.final_pack = 1;
        c.final_monotonic = 1;
        c.print = 0;  // libraries do not print: failures come back as status codes
    }
    Cholmod(const Cholmod& o) : Cholmod() {
        if (o.L) L = cholmod_copy_factor(o.L, &c);
        pinv = o.pinv;
    }
    ~Cholmod() {
        if (L) cholmod_free_factor(&L, &c);
        cholmod_finish(&c);
    }
    void drop() {
        if (L) cholmod_free_factor(&L, &c);
        pinv.clear();
    }
};

QuasiStaticSolver::QuasiStaticSolver() : m_cm(std::make_unique<Cholmod>()) {}
QuasiStaticSolver::~QuasiStaticSolver() = default;
QuasiStaticSolver::QuasiStaticSolver(const QuasiStaticSolver& o)
    : m_cm(std::make_unique<Cholmod>(*o.m_cm)),
      m_firstDof(o.m_firstDof),
      m_platenDof(o.m_platenDof),
      m_dofs(o.m_dofs),
      m_bonds(o.m_bonds),
      m_pairs(o.m_pairs),
      m_wallContacts(o.m_wallContacts) {}

void QuasiStaticSolver::invalidate() {
    m_cm->drop();
    m_bonds.clear();
    m_pairs.clear();
    m_wallContacts.clear();
    m_dofs = 0;
}

void QuasiStaticSolver::buildDofMap(const Simulation& sim) {
    const auto& ps = sim.particles();
    m_firstDof.assign(ps.size(), -1);
    int d = 0;
    for (std::size_t p = 0; p < ps.size(); ++p) {
        if (ps.fixed()[p]) continue;
        m_firstDof[p] = d;
        d += 6;
    }
    m_platenDof = sim.m_state->servo ? d++ : -1;
    m_dofs = d;
}

bool QuasiStaticSolver::factorize(Simulation& sim) {
    const State& im = *sim.m_state;
    const auto& pos = sim.particles().position();
    const auto& rad = sim.particles().radius();
    buildDofMap(sim);
    m_cm->drop();
    m_pairs.clear();
    m_wallContacts.clear();

    const auto tAssembly = std::chrono::steady_clock::now();
    std::vector<Eigen::Triplet<double>> trip;
    std::vector<Mode> modes;
    auto emit = [&]() {
        // Dense local stiffness over the union of the modes' dofs, then its upper triangle.
        std::array<int, 13> dofs{};
        int nd = 0;
        for (const Mode& m : modes)
            for (int a = 0; a < m.nnz; ++a)
                if (std::find(dofs.begin(), dofs.begin() + nd, m.dof[a]) == dofs.begin() + nd)
                    dofs[nd++] = m.dof[a];
        std::array<double, 13 * 13> local{};
        for (const Mode& m : modes)
            for (int a = 0; a < m.nnz; ++a) {
                const int ra = static_cast<int>(
                    std::find(dofs.begin(), dofs.begin() + nd, m.dof[a]) - dofs.begin());
                for (int b = 0; b < m.nnz; ++b) {
                    const int rb = static_cast<int>(
                        std::find(dofs.begin(), dofs.begin() + nd, m.dof[b]) - dofs.begin());
                    local[ra * 13 + rb] += m.k * m.val[a] * m.val[b];
                }
            }
        for (int a = 0; a < nd; ++a)
            for (int b = 0; b < nd; ++b)
                if (dofs[a] <= dofs[b] && local[a * 13 + b] != 0.0)
                    trip.emplace_back(dofs[a], dofs[b], local[a * 13 + b]);
        modes.clear();
    };

    if (const BondStore* bs = sim.bonds()) {
        m_bonds.assign(bs->size(), BondRecord{});
        for (std::size_t b = 0; b < bs->size(); ++b) {
            if (!bs->isActive(static_cast<BondIndex>(b))) continue;
            const ParticleIndex i = bs->i[b], j = bs->j[b];
            const BondFrame fr = bondFrame(pos[i], pos[j], rad[i], rad[j]);
            BondRecord& rec = m_bonds[b];
            rec = {bs->radius[b], fr.nrm, fr.armI, fr.armJ};
            bondModes(m_firstDof[i], m_firstDof[j], fr.nrm, fr.armI, fr.armJ, rec.radius,
                      bs->knBar[b], bs->ksBar[b], modes);
            emit();
        }
    }
    if (im.contactMaterial) {
        const ContactMaterial& cm = *im.contactMaterial;
        for (std::size_t k = 0; k < im.pairI.size(); ++k) {
            if (im.pairNormal[k] <= 0.0) continue;
            const ParticleIndex i = im.pairI[k], j = im.pairJ[k];
            const ContactFrame fr = contactFrame(pos[i], pos[j], rad[i], rad[j]);
            if (fr.overlap <= 0.0) continue;
            const double kn = Kernels::pairKn(cm, rad[i], rad[j]);
            const ContactRecord rec{fr.nrm,
                                    fr.armI,
                                    fr.armJ,
                                    kn,
                                    kn / cm.stiffnessRatio,
                                    atCoulombLimit(im.pairShear[k], cm.friction, im.pairNormal[k])};
            pairModes(m_firstDof[i], m_firstDof[j], rec, modes);
            emit();
            m_pairs.emplace(key(i, j), rec);
        }
    }
    for (std::size_t w = 0; w < im.walls.size(); ++w) {
        const auto& wd = im.walls[w];
        const int dw = (im.servo && im.servo->wall == w) ? m_platenDof : -1;
        for (std::size_t p = 0; p < wd.normalForce.size(); ++p) {
            if (wd.normalForce[p] <= 0.0) continue;
            m_wallContacts.emplace(key(w, p), wallRecord(wd, p, rad[p]));
            wallModes(m_firstDof[p], dw, m_wallContacts.at(key(w, p)), modes);
            emit();
        }
    }
    // Diagonal shift relative to the mean translational and rotational stiffness.
    std::vector<double> diag(m_dofs, 0.0);
    for (const auto& t : trip)
        if (t.row() == t.col()) diag[t.row()] += t.value();
    double meanT = 0.0, meanR = 0.0;
    std::size_t nT = 0, nR = 0;
    for (std::size_t p = 0; p < m_firstDof.size(); ++p) {
        if (m_firstDof[p] < 0) continue;
        for (int a = 0; a < 3; ++a) {
            meanT += diag[m_firstDof[p] + a];
            meanR += diag[m_firstDof[p] + 3 + a];
        }
        nT += 3;
        nR += 3;
    }
    meanT = nT ? meanT / static_cast<double>(nT) : 1.0;
    meanR = nR ? meanR / static_cast<double>(nR) : 1.0;
    for (std::size_t p = 0; p < m_firstDof.size(); ++p) {
        if (m_firstDof[p] < 0) continue;
        for (int a = 0; a < 3; ++a) {
            trip.emplace_back(m_firstDof[p] + a, m_firstDof[p] + a, kRegularisation * meanT);
            trip.emplace_back(m_firstDof[p] + 3 + a, m_firstDof[p] + 3 + a,
                              kRegularisation * meanR);
        }
    }
    if (m_platenDof >= 0) trip.emplace_back(m_platenDof, m_platenDof, kRegularisation * meanT);

    Eigen::SparseMatrix<double, Eigen::ColMajor, int> A(m_dofs, m_dofs);
    A.setFromTriplets(trip.begin(), trip.end());
    A.makeCompressed();
    trip.clear();
    trip.shrink_to_fit();

    cholmod_sparse As{};
    As.nrow = As.ncol = static_cast<std::size_t>(m_dofs);
    As.nzmax = static_cast<std::size_t>(A.nonZeros());
    As.p = A.outerIndexPtr();
    As.i = A.innerIndexPtr();
    As.x = A.valuePtr();
    As.stype = 1;  // upper triangle stored
    As.itype = CHOLMOD_INT;
    As.xtype = CHOLMOD_REAL;
    As.dtype = CHOLMOD_DOUBLE;
    As.sorted = 1;
    As.packed = 1;
    cholmod_common& c = m_cm->c;
    const auto tA = std::chrono::steady_clock::now();
    m_cm->L = cholmod_analyze(&As, &c);
    if (!m_cm->L) return false;
    const auto t0 = std::chrono::steady_clock::now();
    cholmod_factorize(&As, m_cm->L, &c);
    const auto t1 = std::chrono::steady_clock::now();
    engineLog().debug(
        "implicit factorization of {} dofs: nnz(A) {}, nnz(L) {:.3g}, {:.3g} "
        "flops, ordering {}, assembly {:.3f} s, analyse {:.3f} s, factorize {:.3f} s",
        m_dofs, A.nonZeros(), c.lnz, c.fl, c.method[c.selected].ordering,
        std::chrono::duration<double>(tA - tAssembly).count(),
        std::chrono::duration<double>(t0 - tA).count(),
        std::chrono::duration<double>(t1 - t0).count());
    if (c.status != CHOLMOD_OK || m_cm->L->minor < m_cm->L->n) {
        m_cm->drop();
        return false;
    }
    const int* perm = static_cast<const int*>(m_cm->L->Perm);
    m_cm->pinv.assign(m_dofs, 0);
    for (int k = 0; k < m_dofs; ++k) m_cm->pinv[perm[k]] = k;
    return true;
}

bool QuasiStaticSolver::synchronise(Simulation& sim) {
    const State& im = *sim.m_state;
    const auto& pos = sim.particles().position();
    const auto& rad = sim.particles().radius();
    std::vector<Mode> added, removed;

    if (const BondStore* bs = sim.bonds()) {
        for (std::size_t b = 0; b < m_bonds.size(); ++b) {
            BondRecord& rec = m_bonds[b];
            if (rec.radius <= 0.0) continue;
            const ParticleIndex i = bs->i[b], j = bs->j[b];
            if (!bs->isActive(static_cast<BondIndex>(b))) {
                bondModes(m_firstDof[i], m_firstDof[j], rec.n, rec.armI, rec.armJ, rec.radius,
                          bs->knBar[b], bs->ksBar[b], removed);
                rec.radius = 0.0;
                continue;
            }
            const double r = bs->radius[b];
            const double f = (r * r) / (rec.radius * rec.radius);
            const BondFrame fr = bondFrame(pos[i], pos[j], rad[i], rad[j]);
            if (fr.nrm.dot(rec.n) < kFrameRefreshCosine) {
                // The axis turned: the factored modes are replaced by the current ones.
                bondModes(m_firstDof[i], m_firstDof[j], rec.n, rec.armI, rec.armJ, rec.radius,
                          bs->knBar[b], bs->ksBar[b], removed);
                rec = {r, fr.nrm, fr.armI, fr.armJ};
                bondModes(m_firstDof[i], m_firstDof[j], rec.n, rec.armI, rec.armJ, rec.radius,
                          bs->knBar[b], bs->ksBar[b], added);
                continue;
            }
            if (f >= kBondRefreshAreaFraction) continue;
            // Downdate by the difference: the area terms scale with f, the inertia terms with f^2.
            const std::size_t first = removed.size();
            bondModes(m_firstDof[i], m_firstDof[j], rec.n, rec.armI, rec.armJ, rec.radius,
                      bs->knBar[b], bs->ksBar[b], removed);
            for (std::size_t m = first; m < removed.size(); ++m)
                removed[m].k *= (m - first < 3) ? (1.0 - f) : (1.0 - f * f);
            rec.radius = r;
        }
    }
    if (im.contactMaterial) {
        // Both the candidate list and the record map are sorted by (i, j): merge them.
        const ContactMaterial& cm = *im.contactMaterial;
        auto it = m_pairs.begin();
        auto dropUntil = [&](std::uint64_t kk) {
            for (; it != m_pairs.end() && it->first < kk; it = m_pairs.erase(it)) {
                const auto i = static_cast<ParticleIndex>(it->first >> 32);
                const auto j = static_cast<ParticleIndex>(it->first & 0xffffffffu);
                pairModes(m_firstDof[i], m_firstDof[j], it->second, removed);
            }
        };
        for (std::size_t k = 0; k < im.pairI.size(); ++k) {
            const ParticleIndex i = im.pairI[k], j = im.pairJ[k];
            const std::uint64_t kk = key(i, j);
            dropUntil(kk);
            const bool factored = it != m_pairs.end() && it->first == kk;
            const bool touching = im.pairNormal[k] > 0.0;
            const bool sliding =
                touching && atCoulombLimit(im.pairShear[k], cm.friction, im.pairNormal[k]);
            ContactFrame fr{};
            if (touching) fr = contactFrame(pos[i], pos[j], rad[i], rad[j]);
            if (factored && touching && it->second.sliding == sliding &&
                fr.nrm.dot(it->second.n) >= kFrameRefreshCosine) {
                ++it;
                continue;
            }
            if (factored) {
                pairModes(m_firstDof[i], m_firstDof[j], it->second, removed);
                it = m_pairs.erase(it);
            }
            if (touching) {
                const double kn = Kernels::pairKn(cm, rad[i], rad[j]);
                const ContactRecord rec{fr.nrm, fr.armI, fr.armJ, kn, kn / cm.stiffnessRatio,
                                        sliding};
                pairModes(m_firstDof[i], m_firstDof[j], rec, added);
                it = std::next(m_pairs.emplace_hint(it, kk, rec));
            }
        }
        dropUntil(std::numeric_limits<std::uint64_t>::max());
    }
    {
        auto it = m_wallContacts.begin();
        for (std::size_t w = 0; w < im.walls.size(); ++w) {
            const auto& wd = im.walls[w];
            const int dw = (im.servo && im.servo->wall == w) ? m_platenDof : -1;
            auto dropUntil = [&](std::uint64_t kk) {
                for (; it != m_wallContacts.end() && it->first < kk; it = m_wallContacts.erase(it))
                    wallModes(m_firstDof[it->first & 0xffffffffu], dw, it->second, removed);
            };
            for (std::size_t p = 0; p < wd.normalForce.size(); ++p) {
                const std::uint64_t kk = key(w, p);
                dropUntil(kk);
                const bool factored = it != m_wallContacts.end() && it->first == kk;
                const bool touching = wd.normalForce[p] > 0.0;
                const bool sliding = touching && atCoulombLimit(wd.shear[p], wd.material.friction,
                                                                wd.normalForce[p]);
                if (factored && touching && it->second.sliding == sliding) {
                    ++it;
                    continue;
                }
                if (factored) {
                    wallModes(m_firstDof[p], dw, it->second, removed);
                    it = m_wallContacts.erase(it);
                }
                if (touching) {
                    const ContactRecord rec = wallRecord(wd, p, rad[p]);
                    wallModes(m_firstDof[p], dw, rec, added);
                    it = std::next(m_wallContacts.emplace_hint(it, kk, rec));
                }
            }
            dropUntil(key(w + 1, 0));
        }
    }

    // CHOLMOD modifies L D L^T of the permuted matrix by +-C C^T: C's rows are permuted and
    // each column is sqrt(k) v, sorted by row.
    auto modify = [&](std::vector<Mode>& modes, bool update) {
        if (modes.empty()) return true;
        cholmod_common& c = m_cm->c;
        const std::size_t ncol = modes.size();
        std::size_t nnz = 0;
        for (const Mode& m : modes) nnz += static_cast<std::size_t>(m.nnz);
        cholmod_sparse* C = cholmod_allocate_sparse(static_cast<std::size_t>(m_dofs), ncol, nnz, 1,
                                                    1, 0, CHOLMOD_REAL, &c);
        if (!C) return false;
        auto* cp = static_cast<int*>(C->p);
        auto* ci = static_cast<int*>(C->i);
        auto* cx = static_cast<double*>(C->x);
        std::size_t at = 0;
        std::array<std::pair<int, double>, 13> col{};
        for (std::size_t m = 0; m < ncol; ++m) {
            cp[m] = static_cast<int>(at);
            const Mode& md = modes[m];
            const double s = std::sqrt(std::max(md.k, 0.0));
            for (int a = 0; a < md.nnz; ++a) col[a] = {m_cm->pinv[md.dof[a]], s * md.val[a]};
            std::sort(col.begin(), col.begin() + md.nnz);
            for (int a = 0; a < md.nnz; ++a) {
                ci[at] = col[a].first;
                cx[at] = col[a].second;
                ++at;
            }
        }
        cp[ncol] = static_cast<int>(at);
        const int ok = cholmod_updown(update ? 1 : 0, C, m_cm->L, &c);
        cholmod_free_sparse(&C, &c);
        return ok && c.status == CHOLMOD_OK && m_cm->L->minor >= m_cm->L->n;
    };
    const double modes = static_cast<double>(added.size() + removed.size());
    if (modes > std::max(kMinUpdateModes, kMaxUpdateModesPerDof * m_dofs)) {
        engineLog().debug("implicit factor upkeep: {} modes changed, refactoring instead", modes);
        return false;
    }
    // Updates first: the intermediate matrix stays positive definite.
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = modify(added, true) && modify(removed, false);
    engineLog().trace("implicit factor upkeep: {} modes added, {} removed, updown {:.4f} s",
                      added.size(), removed.size(),
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return ok;
}

void QuasiStaticSolver::approachPlaten(Simulation& sim) {
    const State& im = *sim.m_state;
    if (!im.servo || im.walls[im.servo->wall].force > 0.0) return;
    // A platen that touches nothing has no stiffness: bring it into contact first, as the servo
    // would, so that Newton starts from a load path.
    const Wall& w = im.walls[im.servo->wall].wall;
    const auto& pos = sim.particles().position();
    const auto& rad = sim.particles().radius();
    double gap = std::numeric_limits<double>::infinity(), rmin = gap;
    for (std::size_t p = 0; p < pos.size(); ++p) {
        gap = std::min(gap, (pos[p] - w.point).dot(w.normal) - rad[p]);
        rmin = std::min(rmin, rad[p]);
    }
    if (!std::isfinite(gap)) return;
    sim.applyDisplacement([](std::size_t, Vec3&, Vec3&) { return false; }, gap + 1e-6 * rmin);
}

RelaxResult QuasiStaticSolver::solve(Simulation& sim, const RelaxSettings& s) {
    State& im = *sim.m_state;
    RelaxResult r;
    const std::size_t failuresBefore = sim.failures().size();
    if (m_dofs != 0 && m_firstDof.size() != sim.particles().size()) invalidate();
    auto& ps = sim.particles();
    double meanRadius = 0.0;
    for (double rr : ps.radius()) meanRadius += rr;
    meanRadius /= static_cast<double>(std::max<std::size_t>(ps.size(), 1));
    // Bonds break only at equilibrium: Newton iterates are not a physical path.
    struct DeferGuard {
        State& im;
        explicit DeferGuard(State& i) : im(i) { im.deferFailures = true; }
        ~DeferGuard() {
            // Flags of bonds left over strength (a solve that did not finish) must not outlive
            // the deferral: the next force evaluation decides afresh.
            im.deferFailures = false;
            if (im.pendingFailures > 0) {
                std::fill(im.bondFail.begin(), im.bondFail.end(), std::uint8_t{0});
                im.forcesCurrent = false;
            }
            im.pendingFailures = 0;
        }
    } guard(im);
    sim.computeForces();
    approachPlaten(sim);

    // Wall time per phase of the iteration, logged at debug level (where an event's cost goes).
    using Tick = std::chrono::steady_clock;
    std::array<double, 6> phase{};  // ratio, synchronise, factorize, rhs+solve, step, other
    auto lap = [t = Tick::now()](double& into) mutable {
        const auto now = Tick::now();
        into += std::chrono::duration<double>(now - t).count();
        t = now;
    };
    for (int it = 0;; ++it) {
        double ratio = 0.0;
        if (!sim.unbalancedRatio(s.kind, ratio)) {
            r.message = "numerical instability: non-finite forces after " + std::to_string(it) +
                        " implicit iterations";
            r.ratio = ratio;
            break;
        }
        r.ratio = ratio;
        r.servoError = sim.servoError();
        r.iterations = it;
        lap(phase[0]);
        const bool servoOk = !im.servo || r.servoError <= im.servo->tolerance;
        engineLog().trace("implicit iteration {}: ratio {:.3g}, servo error {:.3g}", it, ratio,
                          r.servoError);
        if (ratio <= s.ratio && servoOk) {
            if (im.pendingFailures > 0) {
                // Equilibrium with bonds over strength: break them all, then re-equilibrate
                // (a cascade is a sequence of such equilibria).
                sim.breakPendingFailures();
                continue;
            }
            r.converged = true;
            r.message = "converged";
            break;
        }
        if (it >= kMaxNewtonIterations) {
            r.message = "implicit solve did not converge in " + std::to_string(it) +
                        " iterations: ratio " + std::to_string(ratio);
            break;
        }
        // The updated factor is the tangent of the current state (synchronise refreshes every
        // interaction whose stiffness or frame changed), so a slow iteration is the physics
        // (contacts changing state), not a stale factor: refactoring would not help.
        bool ready = m_cm->L != nullptr;
        if (ready && !synchronise(sim)) ready = false;
        lap(phase[1]);
        if (!ready) {
            ++r.factorizations;
            if (!factorize(sim)) {
                r.message =
                    "implicit solve: the stiffness is not positive definite (a particle "
                    "or the platen has lost every load path)";
                break;
            }
        }
        lap(phase[2]);
        // Right-hand side: the unbalanced generalized forces.
        cholmod_common& c = m_cm->c;
        cholmod_dense* b = cholmod_zeros(static_cast<std::size_t>(m_dofs), 1, CHOLMOD_REAL, &c);
        auto* bx = static_cast<double*>(b->x);
        for (std::size_t p = 0; p < ps.size(); ++p) {
            const int d = m_firstDof[p];
            if (d < 0) continue;
            for (int a = 0; a < 3; ++a) {
                bx[d + a] = ps.force()[p][a];
                bx[d + 3 + a] = ps.torque()[p][a];
            }
        }
        if (m_platenDof >= 0)
            bx[m_platenDof] = im.servo->targetForce - im.walls[im.servo->wall].force;
        cholmod_dense* x = cholmod_solve(CHOLMOD_A, m_cm->L, b, &c);
        cholmod_free_dense(&b, &c);
        if (!x) {
            r.message = "implicit solve: triangular solve failed";
            break;
        }
        const auto* xx = static_cast<const double*>(x->x);
        lap(phase[3]);
        // Small-displacement range: a step that would move something by more than a tenth of
        // a mean radius (a gap to close, a mechanism in the stiffness) is not taken; damped
        // relaxation, which follows a physical path, takes over from the current state.
        double maxStep = 0.0;
        bool finite = true;
        for (std::size_t p = 0; p < ps.size(); ++p) {
            const int d = m_firstDof[p];
            if (d < 0) continue;
            const double step = Vec3(xx[d], xx[d + 1], xx[d + 2]).norm();
            finite = finite && std::isfinite(step);
            maxStep = std::max(maxStep, step);
        }
        if (m_platenDof >= 0) maxStep = std::max(maxStep, std::abs(xx[m_platenDof]));
        if (!finite || maxStep > 0.1 * meanRadius) {
            cholmod_free_dense(&x, &c);
            // Stream formatting: a step of tens of nanometres must not print as 0.000000.
            std::ostringstream os;
            os << "implicit solve: ";
            if (finite)
                os << "a step of " << maxStep << " m leaves the small-displacement range ("
                   << 0.1 * meanRadius << " m, a tenth of the mean radius)";
            else
                os << "non-finite displacement";
            r.message = os.str();
            break;
        }
        sim.applyDisplacement(
            [&](std::size_t p, Vec3& du, Vec3& dtheta) {
                const int d = m_firstDof[p];
                if (d < 0) return false;
                du = Vec3(xx[d], xx[d + 1], xx[d + 2]);
                dtheta = Vec3(xx[d + 3], xx[d + 4], xx[d + 5]);
                return true;
            },
            m_platenDof >= 0 ? xx[m_platenDof] : 0.0);
        cholmod_free_dense(&x, &c);
        lap(phase[4]);
    }
    lap(phase[5]);
    engineLog().debug(
        "implicit solve: {} iterations; s: ratio {:.4f}, synchronise {:.4f}, factorize {:.4f}, "
        "solve {:.4f}, step {:.4f}, other {:.4f}",
        r.iterations, phase[0], phase[1], phase[2], phase[3], phase[4], phase[5]);
    r.failures = sim.failures().size() - failuresBefore;
    return r;
}

}  // namespace agedem::engine::detail
