// Ranks.hpp: MPI (when built with it and launched by mpirun) or one process.
#include "Ranks.hpp"

#ifdef AGEDEM_HAVE_MPI
#include <mpi.h>
#endif

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <thread>

namespace agedem::app {

namespace {

/// True when an MPI launcher started this process (Open MPI, MPICH/Hydra, PMIx).
bool launchedByMpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

int localRanks() {
    for (const char* v : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"})
        if (const char* s = std::getenv(v)) return std::max(1, std::atoi(s));
    return 1;
}

}  // namespace

Ranks::Ranks() {
#ifdef AGEDEM_HAVE_MPI
    if (!launchedByMpi()) return;
    int provided = 0;
    // Only the main thread calls MPI; run threads never do.
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &m_size);
    m_local = std::min(localRanks(), m_size);
    m_mpi = true;
#endif
}

Ranks::~Ranks() {
#ifdef AGEDEM_HAVE_MPI
    if (m_mpi) MPI_Finalize();
#endif
}

int Ranks::cores() const {
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return std::max(1, hw / m_local);
}

std::vector<std::string> Ranks::gather(const std::vector<std::string>& mine) const {
    if (!m_mpi) return mine;
#ifdef AGEDEM_HAVE_MPI
    std::string joined;
    for (const std::string& r : mine) {
        if (r.find('\n') != std::string::npos)
            throw std::invalid_argument("gather: a record holds a newline");
        joined += r + "\n";
    }
    int length = static_cast<int>(joined.size());
    std::vector<int> lengths(static_cast<std::size_t>(m_size)), offsets(lengths.size());
    MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (root()) {
        int total = 0;
        for (std::size_t r = 0; r < lengths.size(); ++r) {
            offsets[r] = total;
            total += lengths[r];
        }
        all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(joined.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                MPI_CHAR, 0, MPI_COMM_WORLD);
    std::vector<std::string> out;
    if (!root()) return out;
    std::size_t start = 0;
    for (std::size_t k = 0; k < all.size(); ++k)
        if (all[k] == '\n') {
            out.push_back(all.substr(start, k - start));
            start = k + 1;
        }
    return out;
#else
    return mine;
#endif
}

std::vector<std::string> runConcurrently(std::size_t n, int concurrent,
                                         const std::function<std::string(std::size_t)>& task) {
    std::vector<std::string> out(n);
    std::vector<std::exception_ptr> errors(n);
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t k = next++; k < n; k = next++) {
            try {
                out[k] = task(k);
            } catch (...) {
                errors[k] = std::current_exception();  // rethrown on the calling thread
            }
        }
    };
    const std::size_t workers =
        std::min<std::size_t>(n, static_cast<std::size_t>(std::max(concurrent, 1)));
    if (workers <= 1) {
        work();
    } else {
        std::vector<std::thread> pool;
        for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(work);
        for (std::thread& t : pool) t.join();
    }
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
    return out;
}

CoreSplit splitCores(int cores, std::size_t tasks, int concurrentSetting, int threadsSetting) {
    CoreSplit s;
    const int t = static_cast<int>(std::max<std::size_t>(tasks, 1));
    s.concurrent = concurrentSetting > 0 ? concurrentSetting : std::clamp(t, 1, std::max(cores, 1));
    s.threads = threadsSetting > 0 ? threadsSetting : std::max(1, cores / s.concurrent);
    return s;
}

}  // namespace agedem::app
