#pragma once
/// `agedem bench`: engine throughput on a bonded assembly, one and two threads in one process.

#include <cstddef>
#include <string>

namespace agedem::scene {

struct BenchOptions {
    std::size_t particles = 20000;  ///< approximate assembly size (>= 1000)
    int repeats = 5;                ///< timed repetitions; medians are reported (>= 1)
    std::string jsonPath;           ///< also write the figures as JSON here ("" = no)
    std::uint64_t seed = 1;
};

/// Runs the benchmark, prints a table and returns 0 (2 on bad options).
int runBench(const BenchOptions& options);

}  // namespace agedem::scene
