/// Set-up and validation of a Simulation, and the order of one cycle. The effects themselves
/// (bonds, contacts, walls, servo, density scaling, integrator) live in their own translation
/// units behind Effects.hpp; relax() and diagnostics() in Relaxation.cpp.

#include "Effects.hpp"
#include "Hash.hpp"
#include "Log.hpp"
#include "QuasiStaticSolver.hpp"
#include "SimulationState.hpp"

#include <agedem/engine/NeighbourGrid.hpp>
#include <agedem/engine/Simulation.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace agedem::engine {

using detail::State;

Simulation::Simulation() : m_state(std::make_unique<State>()) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

Simulation::Simulation(const Simulation& other)
    : m_particles(other.m_particles),
      m_bonds(other.m_bonds ? std::make_unique<BondStore>(*other.m_bonds) : nullptr),
      m_state(std::make_unique<State>(*other.m_state)),
      m_integrator(other.m_integrator),
      m_failures(other.m_failures),
      m_time(other.m_time),
      m_bondEvaluations(other.m_bondEvaluations),
      m_cycles(other.m_cycles) {}

Simulation Simulation::clone() const {
    return Simulation(*this);
}

// ---- set-up ---------------------------------------------------------------------------------

BondStore& Simulation::enableBonds() {
    if (!m_bonds) m_bonds = std::make_unique<BondStore>();
    m_state->setUp = false;
    return *m_bonds;
}

BondIndex Simulation::addBond(ParticleIndex i, ParticleIndex j, const BondMaterial& material,
                              double sigmaC, double tauC) {
    const std::size_t n = m_particles.size();
    if (i >= n || j >= n) {
        std::ostringstream os;
        os << "bond.particles: particle index " << (i >= n ? i : j) << " does not exist (" << n
           << " particles)";
        throw ParameterError(os.str());
    }
    requirePositive("bond.youngsModulus", material.youngsModulus);
    requirePositive("bond.stiffnessRatio", material.stiffnessRatio);
    requirePositive("bond.radiusMultiplier", material.radiusMultiplier);
    const double ri = m_particles.radius()[i], rj = m_particles.radius()[j];
    const double rest = (m_particles.position()[j] - m_particles.position()[i]).norm();
    const double knBar = material.youngsModulus / (ri + rj);  // PFC5: kn_bar = E_bar / L
    const double ksBar = knBar / material.stiffnessRatio;
    BondStore& store = enableBonds();
    return store.add(i, j, rest, material.radiusMultiplier * std::min(ri, rj), knBar, ksBar, sigmaC,
                     tauC);
}

std::size_t Simulation::bondNeighbours(const BondMaterial& material, double gapTolerance,
                                       const StrengthDistribution& strengths) {
    requireNonNegative("bond.gapTolerance", gapTolerance);
    requirePositive("bond.strength.tensileMean", strengths.tensileMean);
    requirePositive("bond.strength.shearMean", strengths.shearMean);
    requireNonNegative("bond.strength.tensileStdDev", strengths.tensileStdDev);
    requireNonNegative("bond.strength.shearStdDev", strengths.shearStdDev);
    if (!(strengths.minFraction > 0.0 && strengths.minFraction < 1.0))
        throw ParameterError("bond.strength.minFraction: must be in (0, 1)");
    const auto& pos = m_particles.position();
    const auto& rad = m_particles.radius();
    if (pos.empty()) return 0;
    const double rmax = *std::max_element(rad.begin(), rad.end());
    NeighbourGrid grid;
    grid.build(pos, 2.0 * rmax + gapTolerance);
    std::vector<std::pair<ParticleIndex, ParticleIndex>> pairs;
    grid.forEachCandidatePair([&](std::uint32_t i, std::uint32_t j) {
        const double gap = (pos[j] - pos[i]).norm() - rad[i] - rad[j];
        if (gap <= gapTolerance) pairs.emplace_back(i, j);
    });
    std::sort(pairs.begin(), pairs.end());
    PortableRng rng(strengths.seed);
    auto draw = [&](double mean, double sd) {
        for (;;) {
            const double v = mean + sd * rng.normal();
            if (v >= strengths.minFraction * mean) return v;
        }
    };
    for (const auto& [i, j] : pairs) {
        const double sc = draw(strengths.tensileMean, strengths.tensileStdDev);
        const double tc = draw(strengths.shearMean, strengths.shearStdDev);
        addBond(i, j, material, sc, tc);
    }
    return pairs.size();
}

void Simulation::enableContacts(const ContactMaterial& material) {
    requirePositive("contact.youngsModulus", material.youngsModulus);
    requirePositive("contact.stiffnessRatio", material.stiffnessRatio);
    requireNonNegative("contact.friction", material.friction);
    m_state->contactMaterial = material;
    m_state->setUp = false;
}
bool Simulation::hasContacts() const {
    return m_state->contactMaterial.has_value();
}

std::size_t Simulation::addWall(const Wall& wall, const ContactMaterial& material) {
    requirePositive("wall.youngsModulus", material.youngsModulus);
    requirePositive("wall.stiffnessRatio", material.stiffnessRatio);
    requireNonNegative("wall.friction", material.friction);
    const double nn = wall.normal.norm();
    if (!(nn > 0.0) || !std::isfinite(nn)) throw ParameterError("wall.normal: must be non-zero");
    State::WallData w;
    w.wall = wall;
    w.wall.normal /= nn;
    w.material = material;
    m_state->walls.push_back(std::move(w));
    m_state->setUp = false;
    return m_state->walls.size() - 1;
}
std::size_t Simulation::wallCount() const {
    return m_state->walls.size();
}
Wall& Simulation::wall(std::size_t w) {
    return m_state->walls.at(w).wall;
}
const Wall& Simulation::wall(std::size_t w) const {
    return m_state->walls.at(w).wall;
}
double Simulation::wallForce(std::size_t w) const {
    return m_state->walls.at(w).force;
}

std::size_t Simulation::wallContactCount(std::size_t w) const {
    const auto& nf = m_state->walls.at(w).normalForce;
    return static_cast<std::size_t>(
        std::count_if(nf.begin(), nf.end(), [](double f) { return f > 0.0; }));
}

void Simulation::enableServo(const ServoSettings& s) {
    if (s.wall >= m_state->walls.size())
        throw ParameterError("servo.wall: wall " + std::to_string(s.wall) + " does not exist");
    requirePositive("servo.targetForce", s.targetForce);
    if (!(s.gainFactor > 0.0 && s.gainFactor <= 1.0))
        throw ParameterError("servo.gainFactor: must be in (0, 1], got " +
                             std::to_string(s.gainFactor));
    requirePositive("servo.maxSpeed", s.maxSpeed);
    requirePositive("servo.tolerance", s.tolerance);
    m_state->servo = s;
}
bool Simulation::hasServo() const {
    return m_state->servo.has_value();
}
const ServoSettings& Simulation::servo() const {
    return m_state->servo.value();
}
void Simulation::setServoTarget(double f) {
    requirePositive("servo.targetForce", f);
    m_state->servo.value().targetForce = f;
}
double Simulation::servoError() const {
    if (!m_state->servo) return 0.0;
    const auto& s = *m_state->servo;
    return std::abs(m_state->walls[s.wall].force - s.targetForce) / s.targetForce;
}

void Simulation::enableLateralPressure(const LateralPressure& lateral) {
    requirePositive("lateral.radius", lateral.radius);
    requireFinite("lateral.pressure", lateral.pressure);
    if (!(lateral.shellDepth >= 0.0))
        throw ParameterError(
            rejection("lateral.shellDepth", "must be >= 0 (m)", lateral.shellDepth));
    m_state->lateral = lateral;
    m_state->setUp = false;
}

double Simulation::lateralForce() const {
    const State& st = *m_state;
    return st.lateral ? std::abs(st.lateral->pressure) * st.lateralArea : 0.0;
}

double Simulation::lateralArea() const {
    return m_state->lateralArea;
}

std::vector<std::pair<ParticleIndex, Vec3>> Simulation::lateralLoads() const {
    const State& st = *m_state;
    std::vector<std::pair<ParticleIndex, Vec3>> out;
    const auto& pos = m_particles.position();
    for (std::size_t k = 0; k < st.lateralCarrier.size(); ++k) {
        const ParticleIndex p = st.lateralCarrier[k];
        const Vec3 q(pos[p].x() - st.lateral->axisPoint.x(), pos[p].y() - st.lateral->axisPoint.y(),
                     0.0);
        const double rho = q.norm();
        out.emplace_back(
            p, rho > 0.0 ? Vec3(-(st.lateralCarrierMagnitude[k] / rho) * q) : Vec3(Vec3::Zero()));
    }
    return out;
}

void Simulation::setGravity(const Vec3& g) {
    for (int d = 0; d < 3; ++d) requireFinite("gravity", g[d]);
    m_state->gravity = g;
    m_state->hasGravity = g.squaredNorm() > 0.0;
}

void Simulation::applyLoad(ParticleIndex p, const Vec3& force, const Vec3& torque) {
    if (p >= m_particles.size())
        throw ParameterError("load.particle: particle index " + std::to_string(p) +
                             " does not exist");
    for (int d = 0; d < 3; ++d) {
        requireFinite("load.force", force[d]);
        requireFinite("load.torque", torque[d]);
    }
    m_state->loads.push_back({p, force, torque});
}

void Simulation::setIntegrator(const IntegratorSettings& s) {
    requireNonNegative("integrator.dt", s.dt);
    if (!(s.localDamping >= 0.0 && s.localDamping < 1.0))
        throw ParameterError("integrator.localDamping: must be in [0, 1), got " +
                             std::to_string(s.localDamping));
    requirePositive("integrator.massSafety", s.massSafety);
    requirePositive("integrator.skinFraction", s.skinFraction);
    if (s.threads < 0) throw ParameterError("integrator.threads: must be >= 0");
    m_integrator = s;
    m_state->setUp = false;
}

namespace {

/// The worker threads a setting asks for: 0 = OpenMP's default.
int workerThreads(int setting) {
#ifdef _OPENMP
    return setting > 0 ? setting : omp_get_max_threads();
#else
    (void)setting;
    return 1;
#endif
}

}  // namespace

void Simulation::setThreads(int threads) {
    if (threads < 0) throw ParameterError("integrator.threads: must be >= 0");
    m_integrator.threads = threads;
    m_state->threads = workerThreads(threads);
}

void Simulation::setup() {
    State& st = *m_state;
    const std::size_t n = m_particles.size();
    if (n == 0) throw ParameterError("particles: the simulation has no particles");
    double rsum = 0.0;
    for (double r : m_particles.radius()) rsum += r;
    st.skin = m_integrator.skinFraction * rsum / static_cast<double>(n);
    st.threads = workerThreads(m_integrator.threads);
    if (m_integrator.dt > 0.0) {
        st.dt = m_integrator.dt;
    } else if (m_integrator.densityScaling) {
        st.dt = 1.0;
    } else {
        // 0.2 x the smallest sqrt(m / k) over particles, from the summed stiffness.
        IntegratorSettings probe = m_integrator;
        probe.densityScaling = true;
        st.dt = 1.0;
        st.pairI.clear();
        st.pairJ.clear();
        st.pairShear.clear();
        detail::rebuildNeighbours(st, m_particles);
        detail::refreshInertia(st, m_particles, m_bonds.get(), probe);
        double dtMin = std::numeric_limits<double>::infinity();
        for (std::size_t p = 0; p < n; ++p) {
            if (m_particles.fixed()[p] || st.invMass[p] == 0.0) continue;
            const double k = 1.0 / (st.invMass[p] * probe.massSafety);  // k dt^2 with dt = 1
            dtMin = std::min(dtMin, std::sqrt(m_particles.mass()[p] / k));
            const double kr = 1.0 / (st.invInertia[p] * probe.massSafety);
            dtMin = std::min(dtMin, std::sqrt(m_particles.inertia()[p] / kr));
        }
        st.dt = std::isfinite(dtMin) ? 0.2 * dtMin : 1e-6;
    }
    if (m_bonds) {
        const std::size_t nb = m_bonds->size();
        for (std::size_t b = 0; b < nb; ++b)
            if (m_bonds->i[b] >= n || m_bonds->j[b] >= n)
                throw ParameterError("bond.particles: bond " + std::to_string(b) +
                                     " refers to an absent particle");
        st.bondFail.assign(nb, 0);
        st.bondIncidence.build(
            n, nb, [&](std::size_t b) { return m_bonds->i[b]; },
            [&](std::size_t b) { return m_bonds->j[b]; });
        st.bondLoads.assign(st.bondIncidence.entries.size(), detail::IncidentLoad{});
        st.bondIncidenceSize = nb;
        st.activeBondsDirty = true;
    }
    for (auto& w : st.walls) {
        w.shear.assign(n, Vec3::Zero());
        w.normalForce.assign(n, 0.0);
    }
    st.pairI.clear();
    st.pairJ.clear();
    st.pairShear.clear();
    detail::rebuildNeighbours(st, m_particles);
    detail::refreshInertia(st, m_particles, m_bonds.get(), m_integrator);
    if (st.lateral) detail::assignLateralCarriers(st, m_particles);
    st.unbalanced.assign(n, 0.0);
    if (st.implicit.solver) st.implicit.solver->invalidate();
    st.setUp = true;
    st.forcesCurrent = false;
    detail::engineLog().debug(
        "setup {} particles, {} bonds, {} candidate pairs, {} walls, dt {:.3g}", n,
        m_bonds ? m_bonds->activeCount() : 0, st.pairI.size(), st.walls.size(), st.dt);
}

// ---- forces ---------------------------------------------------------------------------------

void Simulation::computeForces() {
    evaluateForces(std::nullopt);
}

void Simulation::evaluateForces(std::optional<double> advanceOver) {
    if (!m_state->setUp) setup();
    State& st = *m_state;
    const std::size_t n = m_particles.size();
    const auto& rad = m_particles.radius();

    // Interaction forces, each effect in its own loop; in a cycle each loop first advances its
    // histories over the step just made (one geometry evaluation per pair for both).
    if (m_bonds) {
        const bool bondsChanged = st.activeBondsDirty;
        const std::size_t failing =
            advanceOver
                ? detail::advanceBondsAndComputeForces(st, m_particles, *m_bonds, *advanceOver)
                : detail::computeBondForces(st, m_particles, *m_bonds);
        m_bondEvaluations += st.activeBonds.size();
        st.pendingFailures = st.deferFailures ? failing : 0;
        if (failing > 0 && !st.deferFailures) breakFailingBonds();
        if (st.lateral && (bondsChanged || st.activeBondsDirty))
            detail::handOverDetachedLateralCarriers(st, m_particles, *m_bonds);
    }
    if (st.contactMaterial) {
        if (advanceOver)
            detail::advanceContactsAndComputeForces(st, m_particles, *advanceOver);
        else
            detail::computeContactForces(st, m_particles);
    }

    // Per-particle sums, effect by effect in a fixed order (thread-count independent).
    auto& force = m_particles.force();
    auto& torque = m_particles.torque();
    const int nt = st.threads;
    // The per-particle passes run on the threads too: done by one of them while the others
    // wait, they cost a cycle its parallel speed-up on a model of a few thousand particles.
#pragma omp parallel for schedule(static) num_threads(nt) if (n > detail::kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) {
        force[p].setZero();
        torque[p].setZero();
    }
    if (m_bonds) detail::addBondLoads(st, force, torque);
    if (st.contactMaterial) detail::addContactLoads(st, force, torque);
    // A cycle evaluates forces with advanceOver set, and only after it found the lists valid.
    if (!st.walls.empty())
        detail::addWallLoads(
            st, m_particles, force, torque,
            advanceOver ? detail::WallScope::Candidates : detail::WallScope::AllParticles);
    if (st.hasGravity) detail::addGravity(st, m_particles, force);
    detail::addAppliedLoads(st, force, torque);
    if (st.lateral) detail::addLateralPressure(st, m_particles, force);

    // Unbalanced load per particle: force plus torque over the radius (a force-equivalent), so
    // that a pure moment load is not mistaken for equilibrium.
    const auto& fixed = m_particles.fixed();
#pragma omp parallel for schedule(static) num_threads(nt) if (n > detail::kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p)
        st.unbalanced[p] = fixed[p] ? 0.0 : force[p].norm() + torque[p].norm() / rad[p];
    st.forcesCurrent = true;
}

void Simulation::breakFailingBonds() {
    State& st = *m_state;
    BondStore& bs = *m_bonds;
    for (const BondIndex b : st.activeBonds) {
        if (!st.bondFail[b]) continue;
        recordFailure(b, strengthFailureCause(st.bondFail[b] == 2, bs.radius[b], bs.radius0[b]));
        bs.markBroken(b);
        st.bondFail[b] = 0;
    }
    st.activeBondsDirty = true;
    st.reach.dirty = true;
}

std::size_t Simulation::breakPendingFailures() {
    State& st = *m_state;
    if (!m_bonds || st.pendingFailures == 0) return 0;
    const std::size_t broken = st.pendingFailures;
    breakFailingBonds();
    st.pendingFailures = 0;
    st.forcesCurrent = false;
    computeForces();
    return broken;
}

void Simulation::applyDisplacement(const DisplacementField& field, double platenShift) {
    State& st = *m_state;
    const double dt = st.dt;
    const std::size_t n = m_particles.size();
    auto& pos = m_particles.position();
    auto& vel = m_particles.velocity();
    auto& omg = m_particles.angularVelocity();
    // The step is a kinematic motion over one step dt: velocities carry it into the history
    // increments, then everything is left at rest. Fixed particles and walls other than the
    // servo platen hold still (their prescribed velocities are restored afterwards).
    std::vector<std::pair<std::size_t, std::pair<Vec3, Vec3>>> fixedVelocity;
    for (std::size_t p = 0; p < n; ++p) {
        Vec3 du = Vec3::Zero(), dth = Vec3::Zero();
        if (m_particles.fixed()[p]) {
            fixedVelocity.push_back({p, {vel[p], omg[p]}});
            vel[p].setZero();
            omg[p].setZero();
            continue;
        }
        if (!field(p, du, dth)) {
            du.setZero();
            dth.setZero();
        }
        vel[p] = du / dt;
        omg[p] = dth / dt;
        pos[p] += du;
    }
    std::vector<Vec3> wallVelocity;
    for (std::size_t w = 0; w < st.walls.size(); ++w) {
        Wall& wall = st.walls[w].wall;
        wallVelocity.push_back(wall.velocity);
        const bool platen = st.servo && st.servo->wall == w;
        wall.velocity = platen ? Vec3((platenShift / dt) * wall.normal) : Vec3::Zero();
        if (platen) wall.point += platenShift * wall.normal;
    }
    detail::applyDeformationIncrements(st, m_particles, m_bonds.get(), dt);
    for (std::size_t p = 0; p < n; ++p) {
        vel[p].setZero();
        omg[p].setZero();
    }
    for (const auto& [p, v] : fixedVelocity) {
        vel[p] = v.first;
        omg[p] = v.second;
    }
    for (std::size_t w = 0; w < st.walls.size(); ++w) {
        const bool platen = st.servo && st.servo->wall == w;
        st.walls[w].wall.velocity = platen ? Vec3::Zero() : wallVelocity[w];
    }
    detail::refreshNeighboursIfStale(st, m_particles, m_bonds.get(), m_integrator);
    computeForces();
}

// ---- one cycle ------------------------------------------------------------------------------

namespace detail {

void applyDeformationIncrements(State& st, const ParticleStore& ps, BondStore* bonds, double dt) {
    if (bonds) applyBondIncrements(st, ps, *bonds, dt);
    if (st.contactMaterial) applyContactIncrements(st, ps, dt);
    if (!st.walls.empty()) applyWallIncrements(st, ps, dt, WallScope::AllParticles);
}

void refreshNeighbours(State& st, const ParticleStore& ps, const BondStore* bonds,
                       const IntegratorSettings& is) {
    rebuildNeighbours(st, ps);
    refreshInertia(st, ps, bonds, is);
}

bool refreshNeighboursIfStale(State& st, const ParticleStore& ps, const BondStore* bonds,
                              const IntegratorSettings& is) {
    if (!verletSkinExceeded(st, ps)) return false;
    refreshNeighbours(st, ps, bonds, is);
    return true;
}

}  // namespace detail

void Simulation::cycle() {
    if (!m_state->setUp) setup();
    State& st = *m_state;
    if (!st.forcesCurrent) computeForces();
    if (st.servo) detail::updateServo(st, m_integrator);
    if (st.reach.dirty) detail::updateModelReach(st, m_particles, m_bonds.get());
    detail::leapfrog(st, m_particles, m_integrator);
    ++m_cycles;
    // Deformation increments from the motion just made (P&C 2004 incremental shear, twist and
    // bending; contact shear with Coulomb slip), on the candidate lists the motion started
    // from. When they stay valid, the bonds and contacts advance in the same pass as their
    // forces; when this step moved something past half the skin, the histories advance first
    // and the lists are rebuilt before the forces (a pair that first touched in this step is
    // not in the old lists, and starts with no shear).
    if (detail::verletSkinExceeded(st, m_particles)) {
        detail::applyDeformationIncrements(st, m_particles, m_bonds.get(), st.dt);
        detail::refreshNeighbours(st, m_particles, m_bonds.get(), m_integrator);
        computeForces();
        return;
    }
    if (!st.walls.empty())
        detail::applyWallIncrements(st, m_particles, st.dt, detail::WallScope::Candidates);
    evaluateForces(st.dt);
}

// ---- bond access for the clocks ----------------------------------------------------------------

void Simulation::breakBond(BondIndex b, FailureCause cause) {
    if (!m_bonds || b >= m_bonds->size())
        throw ParameterError("bond: index " + std::to_string(b) + " does not exist");
    BondStore& bs = *m_bonds;
    if (!bs.isActive(b)) return;
    recordFailure(b, cause);
    bs.markBroken(b);
    if (2 * std::size_t{b} + 1 < m_state->bondIncidence.slot.size())  // a bond of the last set-up
        detail::clearIncidentLoads(m_state->bondIncidence, m_state->bondLoads, b);
    m_state->activeBondsDirty = true;
    m_state->reach.dirty = true;
    m_state->forcesCurrent = false;
}

void Simulation::recordFailure(BondIndex b, FailureCause cause) {
    const BondStore& bs = *m_bonds;
    const auto st = bondStress(b);
    BondFailure f;
    f.bond = bs.id[b];
    f.particle1 = m_particles.id()[bs.i[b]];
    f.particle2 = m_particles.id()[bs.j[b]];
    f.time = m_time;
    f.cause = cause;
    f.sigma = st.sigma;
    f.tau = st.tau;
    f.radius = bs.radius[b];
    f.initialRadius = bs.radius0[b];
    f.position = 0.5 * (m_particles.position()[bs.i[b]] + m_particles.position()[bs.j[b]]);
    m_failures.push_back(f);
}

void Simulation::setBondRadius(BondIndex b, double rb) {
    if (!m_bonds || b >= m_bonds->size())
        throw ParameterError("bond: index " + std::to_string(b) + " does not exist");
    requirePositive("bond.radius", rb);
    m_bonds->radius[b] = rb;
    m_state->forcesCurrent = false;
}

pbond::Deformation Simulation::bondDeformation(BondIndex b) const {
    const BondStore& bs = *m_bonds;
    const auto& pos = m_particles.position();
    const double dist = (pos[bs.j[b]] - pos[bs.i[b]]).norm();
    return {dist - bs.restLength[b], bs.shear[b].norm(), std::abs(bs.twist[b]), bs.bend[b].norm()};
}

pbond::Stress Simulation::bondStress(BondIndex b) const {
    const BondStore& bs = *m_bonds;
    return pbond::stressFromDeformation(bondDeformation(b), bs.radius[b], bs.knBar[b], bs.ksBar[b]);
}

pbond::Loads Simulation::bondLoads(BondIndex b) const {
    const BondStore& bs = *m_bonds;
    if (!bs.isActive(b)) return {0.0, 0.0, 0.0, 0.0};
    return pbond::loadsFromDeformation(bondDeformation(b), bs.radius[b], bs.knBar[b], bs.ksBar[b]);
}

std::vector<std::string> Simulation::effects() const {
    std::vector<std::string> out;
    if (m_bonds) out.push_back("bonds");
    if (m_state->contactMaterial) out.push_back("contacts");
    if (!m_state->walls.empty()) out.push_back("walls");
    if (m_state->servo) out.push_back("servo");
    if (m_state->hasGravity) out.push_back("gravity");
    if (!m_state->loads.empty()) out.push_back("loads");
    if (m_state->lateral) out.push_back("lateral");
    return out;
}

std::vector<ContactRecord> Simulation::contactRecords() const {
    std::vector<ContactRecord> out;
    const State& st = *m_state;
    const auto& pos = m_particles.position();
    const auto& rad = m_particles.radius();
    for (std::size_t k = 0; k < st.pairNormal.size(); ++k) {
        if (st.pairNormal[k] <= 0.0) continue;
        const ParticleIndex i = st.pairI[k], j = st.pairJ[k];
        const Vec3 nrm = (pos[j] - pos[i]).normalized();
        const double overlap = rad[i] + rad[j] - (pos[j] - pos[i]).norm();
        out.push_back(
            {i, j, -1, st.pairNormal[k], st.pairShear[k], pos[i] + (rad[i] - 0.5 * overlap) * nrm});
    }
    for (std::size_t w = 0; w < st.walls.size(); ++w) {
        const auto& wd = st.walls[w];
        for (std::size_t p = 0; p < wd.normalForce.size(); ++p) {
            if (wd.normalForce[p] <= 0.0) continue;
            out.push_back({static_cast<ParticleIndex>(p), static_cast<ParticleIndex>(p),
                           static_cast<int>(w), wd.normalForce[p], wd.shear[p],
                           pos[p] - rad[p] * wd.wall.normal});
        }
    }
    return out;
}

std::uint64_t Simulation::stateHash() const {
    detail::Fnv1a h;
    const auto& ps = m_particles;
    h.bytes(ps.position().data(), ps.size() * sizeof(Vec3));
    h.bytes(ps.velocity().data(), ps.size() * sizeof(Vec3));
    h.bytes(ps.angularVelocity().data(), ps.size() * sizeof(Vec3));
    if (m_bonds) {
        h.bytes(m_bonds->radius.data(), m_bonds->size() * sizeof(double));
        h.bytes(m_bonds->state.data(), m_bonds->size() * sizeof(BondState));
    }
    for (const auto& wd : m_state->walls) h.bytes(wd.wall.point.data(), sizeof(Vec3));
    return h.digest();
}

}  // namespace agedem::engine