#pragma once
// Private to agedem_scene: the FNV-1a hash of checkpoint checksums and kept-run names.

#include <cstdint>
#include <string>

namespace agedem::scene::detail {

inline std::uint64_t fnv1a(const std::string& bytes) {
    std::uint64_t h = 1469598103934665603ull;
    for (const char c : bytes) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ull;
    }
    return h;
}

}  // namespace agedem::scene::detail
