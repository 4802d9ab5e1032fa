#pragma once
/// 64-bit FNV-1a, the one hash of the engine's determinism checks (Simulation::stateHash,
/// packingHash). Not installed.

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace agedem::engine::detail {

class Fnv1a {
  public:
    /// Mixes n bytes in memory order.
    void bytes(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < n; ++k) {
            m_h ^= p[k];
            m_h *= kPrime;
        }
    }
    /// Mixes the bit pattern of v, least significant byte first (independent of endianness).
    void value(double v) {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        for (int k = 0; k < 8; ++k) {
            m_h ^= (bits >> (8 * k)) & 0xffu;
            m_h *= kPrime;
        }
    }
    std::uint64_t digest() const { return m_h; }

  private:
    static constexpr std::uint64_t kOffset = 1469598103934665603ull;
    static constexpr std::uint64_t kPrime = 1099511628211ull;
    std::uint64_t m_h = kOffset;
};

}  // namespace agedem::engine::detail
