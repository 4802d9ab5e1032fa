/// Body forces (gravity, on the physical mass) and constant applied loads.

#include "../Effects.hpp"

namespace agedem::engine::detail {

void addGravity(const State& st, const ParticleStore& ps, std::vector<Vec3>& force) {
    const std::size_t n = ps.size();
    const int nt = st.threads;
#pragma omp parallel for schedule(static) num_threads(nt) if (n > kParallelThreshold)
    for (std::size_t p = 0; p < n; ++p) force[p] += ps.mass()[p] * st.gravity;
}

void addAppliedLoads(const State& st, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
    for (const auto& l : st.loads) {
        force[l.p] += l.force;
        torque[l.p] += l.torque;
    }
}

}  // namespace agedem::engine::detail
