#pragma once
// The processes of `mpirun -n N agedem sweep|calibrate` (docs/calibration.md, "MPI"): which
// rank this is, how many cores it may fill, and gathering the ranks' results on rank 0. MPI is
// initialised only when the process was started by an MPI launcher (its environment says so);
// otherwise, or in a build without MPI, this is rank 0 of 1 and nothing touches MPI.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace agedem::app {

class Ranks {
  public:
    Ranks();
    ~Ranks();
    Ranks(const Ranks&) = delete;
    Ranks& operator=(const Ranks&) = delete;

    int rank() const { return m_rank; }
    int size() const { return m_size; }
    bool root() const { return m_rank == 0; }
    /// Cores this rank may fill: the machine's cores over the ranks sharing the machine.
    int cores() const;
    /// Every rank's records on rank 0 (rank order, each rank's in its order); {} elsewhere.
    /// Records are single lines (no '\n').
    std::vector<std::string> gather(const std::vector<std::string>& mine) const;

  private:
    int m_rank = 0;
    int m_size = 1;
    int m_local = 1;  ///< ranks on this machine
    bool m_mpi = false;
};

/// Runs task(k) for k in [0, n) on `concurrent` threads (>= 1); results in task order.
std::vector<std::string> runConcurrently(std::size_t n, int concurrent,
                                         const std::function<std::string(std::size_t)>& task);

/// How one rank splits its cores: `concurrent` runs at once, `threads` engine threads each.
struct CoreSplit {
    int concurrent = 1;
    int threads = 1;
};
/// 0 in a setting = automatic: as many concurrent runs as tasks up to the cores, the remaining
/// cores as engine threads of each run.
CoreSplit splitCores(int cores, std::size_t tasks, int concurrentSetting, int threadsSetting);

}  // namespace agedem::app
