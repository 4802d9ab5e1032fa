#pragma once
/// On-disk cache of generated packings. A packing is a pure function of its PackingSpec and of
/// the packing algorithm (Packing.hpp, "Determinism"), so a file keyed by both can stand in for
/// generatePacking() bit for bit.
///
/// Key: FNV-1a over a canonical serialisation of every PackingSpec field (bit patterns of the
/// doubles, the domain's variant index, the radius field's kind) and kPackingAlgorithmVersion.
/// The file (DIR/packing-<key hex>.bin) holds a header (magic, format and algorithm versions,
/// key, the serialised spec itself, particle count), the positions, radii and stats, and an
/// FNV-1a checksum of everything before it. A load accepts the file only if every one of these
/// matches (the stored spec is compared byte for byte, so a key collision is a miss, not wrong
/// data); anything else is a miss and the packing is generated and written again. Writes go to a
/// unique temporary file in DIR that is renamed over the target, so a reader sees either the old
/// file, the new one or none, never a torn one, whatever the number of concurrent writers.
///
/// Byte order is fixed (little-endian) so a cache directory can be shared between machines;
/// whether two machines generate the same packing is a separate question (Packing.hpp).

#include <agedem/engine/Packing.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace agedem::engine {

/// Version of the packing algorithm's output. Any change to Packing.cpp or packing/ that can
/// change a single bit of a packing must bump it, which invalidates every cached file.
inline constexpr std::uint32_t kPackingAlgorithmVersion = 1;

/// The cache key of a spec (includes kPackingAlgorithmVersion).
std::uint64_t packingCacheKey(const PackingSpec& spec);

class PackingCache {
  public:
    enum class Lookup : std::uint8_t {
        Hit,       ///< a valid file was loaded
        Miss,      ///< no file
        Rejected,  ///< a file was there but failed validation (corrupt, other version or spec)
    };

    /// Creates dir (and parents) when missing. Throws ParameterError when dir is empty or
    /// cannot be created.
    explicit PackingCache(std::filesystem::path dir);

    /// The cached packing of spec, or a freshly generated one that is then stored. A failure to
    /// write the file is logged (warning) and does not fail the call.
    PackingResult getOrGenerate(const PackingSpec& spec);

    /// The cached packing of spec, or nullopt when there is none or it fails validation.
    /// stats.wallSeconds is that of the original generation.
    std::optional<PackingResult> load(const PackingSpec& spec) const;
    /// Writes the packing of spec atomically (temporary file + rename). Throws ParameterError
    /// when the file cannot be written.
    void store(const PackingSpec& spec, const PackingResult& packing) const;

    std::filesystem::path pathFor(const PackingSpec& spec) const;
    const std::filesystem::path& directory() const { return m_dir; }
    /// What the last getOrGenerate / load call found.
    Lookup lastLookup() const { return m_last; }

  private:
    std::filesystem::path m_dir;
    mutable Lookup m_last = Lookup::Miss;
};

/// generatePacking(spec) through a cache in dir, or without one when dir is empty.
PackingResult generatePackingCached(const PackingSpec& spec, const std::string& dir);

}  // namespace agedem::engine
