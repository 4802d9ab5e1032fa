#pragma once
/// Every combination of one index per axis, for the grids of sweeps and calibrations (not
/// installed).
#include <cstddef>
#include <vector>

namespace agedem::scene::detail {

/// All index tuples (i_0, ..., i_{n-1}) with 0 <= i_k < sizes[k], the last axis varying
/// fastest; empty when there are no axes or one of them is empty.
inline std::vector<std::vector<std::size_t>> cartesianProduct(
    const std::vector<std::size_t>& sizes) {
    std::vector<std::vector<std::size_t>> out;
    if (sizes.empty()) return out;
    for (const std::size_t n : sizes)
        if (n == 0) return out;
    std::vector<std::size_t> at(sizes.size(), 0);
    for (;;) {
        out.push_back(at);
        std::size_t k = sizes.size();
        while (k > 0) {
            --k;
            if (++at[k] < sizes[k]) break;
            at[k] = 0;
            if (k == 0) return out;
        }
    }
}

}  // namespace agedem::scene::detail
