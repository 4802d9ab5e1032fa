#pragma once
/// The effects of a Simulation as free functions over detail::State (not installed).
///
/// Each block below is one translation unit. An effect has up to three parts:
///  * compute...Forces: its interaction forces from the current geometry and histories;
///  * add...Loads: adds them to the per-particle force and torque sums, in a fixed order, so
///    that the sums do not depend on the thread count;
///  * apply...Increments: advances its history (shear, twist, bending) for the current
///    particle and wall velocity field over a step dt.
/// Simulation::computeForces() and applyDeformationIncrements() (Simulation.cpp) call them in
/// evaluation order; adding an effect is one file here plus one call line in each. A cycle
/// fuses the bond and contact increments with their forces (advance...AndComputeForces); an
/// effect without such a pass keeps its increments in the cycle's own line.

#include "SimulationState.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace agedem::engine::detail {

// ---- bonds (effects/Bonds.cpp) -----------------------------------------------------------------

/// Rebuilds the compact list of active bond slots after bonds broke (both force and
/// deformation passes loop over it).
void refreshActiveBonds(State& st, const BondStore& bs);
/// Bond forces and moments from the stored total deformation and the current radius. Bonds at
/// or over strength get zero loads and a cause in st.bondFail; returns how many.
std::size_t computeBondForces(State& st, const ParticleStore& ps, const BondStore& bs);
void addBondLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque);
/// Incremental shear, twist and bending of every active bond, and the new axis.
void applyBondIncrements(State& st, const ParticleStore& ps, BondStore& bs, double dt);
/// applyBondIncrements then computeBondForces in one pass (one bond frame per bond), for a
/// cycle, where nothing between the two reads or writes bond state.
std::size_t advanceBondsAndComputeForces(State& st, const ParticleStore& ps, BondStore& bs,
                                         double dt);

// ---- particle-particle contacts (effects/Contacts.cpp) -----------------------------------------

void computeContactForces(State& st, const ParticleStore& ps);
void addContactLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque);
/// Incremental contact shear force with Coulomb slip; history dropped when a pair separates.
void applyContactIncrements(State& st, const ParticleStore& ps, double dt);
/// applyContactIncrements then computeContactForces in one pass (one contact frame per pair).
void advanceContactsAndComputeForces(State& st, const ParticleStore& ps, double dt);

// ---- neighbour lists (effects/Neighbours.cpp) --------------------------------------------------

/// Builds (or rebuilds) the contact candidate list within the Verlet skin, carrying shear
/// history over by a merge of the old and new sorted pair lists; records the reference
/// positions of particles and walls.
void rebuildNeighbours(State& st, const ParticleStore& ps);
/// True when a particle or a wall moved more than half the skin since the last rebuild (a pair
/// not listed could then touch). False when no effect uses the lists.
bool verletSkinExceeded(const State& st, const ParticleStore& ps);
/// The box within which a particle can touch the body of the model (State::reach): the fixed
/// particles and the bonded clusters that carry a load or are the largest, at the reference
/// positions of the last rebuild and with the bonds active now; the other bonded clusters are
/// the fragments. Reads the forces of the last evaluation.
void updateModelReach(State& st, const ParticleStore& ps, const BondStore* bonds);
/// True when the summed force on these particles is zero up to the rounding of the per-particle
/// sums: the bonds between them cancel and nothing else acts on them.
bool carriesNoNetLoad(const ParticleStore& ps, std::span<const ParticleIndex> members);

// ---- walls (effects/Walls.cpp) -----------------------------------------------------------------

/// Which particles a wall pass visits: the wall's candidate list, valid only while nothing has
/// moved past half the skin since the last neighbour build (within a cycle that found the
/// lists valid), or every particle (anywhere else: after positions were set directly, say).
enum class WallScope { Candidates, AllParticles };

/// Particle-wall contact forces, added to the per-particle sums after the interaction loads;
/// also sets each wall's summed normal force and contact stiffness.
void addWallLoads(State& st, const ParticleStore& ps, std::vector<Vec3>& force,
                  std::vector<Vec3>& torque, WallScope scope);
void applyWallIncrements(State& st, const ParticleStore& ps, double dt, WallScope scope);
/// Rebuilds a wall's candidate list from the positions x of the last neighbour build (its
/// refPoint and refNormal must be those of that build), and clears the histories of the
/// particles left out.
void rebuildWallCandidates(State::WallData& wd, const std::vector<Vec3>& x,
                           const std::vector<double>& rad, double skin);

// ---- body forces and applied loads (effects/BodyForces.cpp) ------------------------------------

void addGravity(const State& st, const ParticleStore& ps, std::vector<Vec3>& force);
void addAppliedLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque);

// ---- lateral pressure on a cylinder side (effects/LateralPressure.cpp) -------------------------

/// Chooses the carrier particles of the side cells and their areas (docs/physics.md, "Lateral
/// pressure").
void assignLateralCarriers(State& st, const ParticleStore& ps);
/// Hands the patch of every carrier that has lost its last active bond to the nearest particle
/// that still has one (docs/physics.md, "Lateral pressure").
void handOverDetachedLateralCarriers(State& st, const ParticleStore& ps, const BondStore& bs);
/// Adds the inward pressure force of every carrier.
void addLateralPressure(const State& st, const ParticleStore& ps, std::vector<Vec3>& force);

// ---- servo platen (effects/Servo.cpp) ----------------------------------------------------------

/// Sets the servo wall's velocity for the next step from its force error.
void updateServo(State& st, const IntegratorSettings& is);

// ---- density scaling (DensityScaling.cpp) ------------------------------------------------------

/// Inverse masses and inertias: physical, or scaled so that st.dt is stable.
void refreshInertia(State& st, const ParticleStore& ps, const BondStore* bonds,
                    const IntegratorSettings& is);

// ---- integrator (Integrator.cpp) ---------------------------------------------------------------

/// One leapfrog step of every particle, with Cundall local damping, FIRE or adaptive viscous
/// damping (is.damping), then the walls move with their velocities.
void leapfrog(State& st, ParticleStore& ps, const IntegratorSettings& is);
/// FIRE and adaptive viscous damping start every relaxation afresh (FIRE from its initial
/// mixing, adaptive damping with no rate and no previous forces).
void resetDampingState(State& st);

// ---- one cycle (Simulation.cpp) ----------------------------------------------------------------

/// Advances every history (bonds, contacts, walls) for the current particle and wall velocity
/// field over dt. Independent of how the motion was made: a solver that moves particles by a
/// displacement increment du sets v = du / dt and calls this.
void applyDeformationIncrements(State& st, const ParticleStore& ps, BondStore* bonds, double dt);
/// Rebuilds the neighbour lists and the scaled inertias (which follow the contacts).
void refreshNeighbours(State& st, const ParticleStore& ps, const BondStore* bonds,
                       const IntegratorSettings& is);
/// refreshNeighbours() when the Verlet skin is exceeded; returns whether it did.
bool refreshNeighboursIfStale(State& st, const ParticleStore& ps, const BondStore* bonds,
                              const IntegratorSettings& is);

}  // namespace agedem::engine::detail
