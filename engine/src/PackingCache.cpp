#include <agedem/engine/PackingCache.hpp>
#include <agedem/engine/Types.hpp>

#include "Hash.hpp"
#include "Log.hpp"

#include <unistd.h>
#include <array>
#include <atomic>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <system_error>
#include <thread>
#include <variant>

namespace agedem::engine {

namespace {

constexpr std::array<char, 8> kMagic = {'A', 'G', 'D', 'M', 'P', 'A', 'C', 'K'};
/// Layout of the file itself (not of the packing algorithm).
constexpr std::uint32_t kFormatVersion = 1;

/// Little-endian byte writer (fixed byte order, see PackingCache.hpp).
class Writer {
  public:
    void u8(std::uint8_t v) { m_out.push_back(static_cast<char>(v)); }
    void u32(std::uint32_t v) {
        for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
    }
    void u64(std::uint64_t v) {
        for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
    }
    void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
    void f64(double v) {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        u64(bits);
    }
    void vec(const Vec3& v) {
        for (int k = 0; k < 3; ++k) f64(v[k]);
    }
    void bytes(const std::string& s) {
        u64(s.size());
        m_out += s;
    }
    void raw(const std::string& s) { m_out += s; }
    const std::string& str() const { return m_out; }

  private:
    std::string m_out;
};

/// Bounds-checked reader over a loaded file: any read past the end makes the file invalid.
class Reader {
  public:
    Reader(const std::string& in, std::size_t end) : m_in(in), m_end(end) {}
    bool ok() const { return m_ok; }
    std::size_t remaining() const { return m_ok ? m_end - m_pos : 0; }
    std::uint8_t u8() {
        if (!need(1)) return 0;
        return static_cast<std::uint8_t>(m_in[m_pos++]);
    }
    std::uint32_t u32() {
        std::uint32_t v = 0;
        for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(u8()) << (8 * k);
        return v;
    }
    std::uint64_t u64() {
        std::uint64_t v = 0;
        for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(u8()) << (8 * k);
        return v;
    }
    std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
    double f64() {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
    }
    Vec3 vec() {
        Vec3 v;
        for (int k = 0; k < 3; ++k) v[k] = f64();
        return v;
    }
    std::string bytes() {
        const std::uint64_t n = u64();
        if (!need(n)) return {};
        std::string s = m_in.substr(m_pos, n);
        m_pos += n;
        return s;
    }

  private:
    bool need(std::uint64_t n) {
        if (!m_ok || n > m_end - m_pos) m_ok = false;
        return m_ok;
    }
    const std::string& m_in;
    std::size_t m_end;
    std::size_t m_pos = 0;
    bool m_ok = true;
};

/// Every PackingSpec field, in declaration order, as bit patterns. A new field must be added
/// here (a spec that differs only in it would otherwise share a file).
std::string canonicalSpec(const PackingSpec& s) {
    static_assert(std::variant_size_v<PackingDomain> == 3, "canonicalSpec: new domain kind");
    Writer w;
    w.u32(kPackingAlgorithmVersion);
    w.u32(static_cast<std::uint32_t>(s.domain.index()));
    if (const auto* b = std::get_if<BoxDomain>(&s.domain)) {
        w.vec(b->lo);
        w.vec(b->hi);
    } else if (const auto* c = std::get_if<CylinderDomain>(&s.domain)) {
        w.vec(c->centre);
        w.f64(c->radius);
        w.f64(c->height);
    } else if (const auto* h = std::get_if<HemisphereDomain>(&s.domain)) {
        w.vec(h->centre);
        w.f64(h->radius);
        w.u8(h->domeUp ? 1 : 0);
    }
    const RadiusField& r = s.radius;
    w.u32(static_cast<std::uint32_t>(r.kind));
    w.f64(r.radius);
    w.f64(r.nearRadius);
    w.f64(r.farRadius);
    w.vec(r.origin);
    w.vec(r.normal);
    w.f64(r.length);
    w.f64(r.exponent);
    w.f64(r.relativeSpread);
    w.u64(s.count);
    w.f64(s.porosity);
    w.u64(s.seed);
    w.f64(s.maxOverlapFraction);
    w.f64(s.jammedOverlap);
    w.f64(s.contactGapFraction);
    w.f64(s.forceRatio);
    w.i64(s.maxIterations);
    return w.str();
}

std::uint64_t fnv(const std::string& s, std::size_t n) {
    detail::Fnv1a h;
    h.bytes(s.data(), n);
    return h.digest();
}

void writeStats(Writer& w, const PackingStats& s) {
    w.u64(s.count);
    for (double v :
         {s.domainVolume, s.porosity, s.meanRadius, s.minRadius, s.maxRadius, s.radiusScale,
          s.meanOverlapFraction, s.maxOverlapFraction, s.maxWallOverlapFraction, s.gapTolerance})
        w.f64(v);
    w.u64(s.contactPairs);
    for (double v : {s.meanCoordination, s.rattlerFraction, s.stressIsotropy, s.fabricIsotropy,
                     s.jammedPorosity, s.finalForceRatio})
        w.f64(v);
    w.i64(s.iterations);
    w.i64(s.neighbourRebuilds);
    w.u8(s.converged ? 1 : 0);
    w.f64(s.wallSeconds);
    w.bytes(s.message);
}

PackingStats readStats(Reader& r) {
    PackingStats s;
    s.count = r.u64();
    for (double* v : {&s.domainVolume, &s.porosity, &s.meanRadius, &s.minRadius, &s.maxRadius,
                      &s.radiusScale, &s.meanOverlapFraction, &s.maxOverlapFraction,
                      &s.maxWallOverlapFraction, &s.gapTolerance})
        *v = r.f64();
    s.contactPairs = r.u64();
    for (double* v : {&s.meanCoordination, &s.rattlerFraction, &s.stressIsotropy, &s.fabricIsotropy,
                      &s.jammedPorosity, &s.finalForceRatio})
        *v = r.f64();
    s.iterations = r.i64();
    s.neighbourRebuilds = r.i64();
    s.converged = r.u8() != 0;
    s.wallSeconds = r.f64();
    s.message = r.bytes();
    return s;
}

std::string encode(const std::string& spec, std::uint64_t key, const PackingResult& p) {
    Writer w;
    w.raw(std::string(kMagic.begin(), kMagic.end()));
    w.u32(kFormatVersion);
    w.u32(kPackingAlgorithmVersion);
    w.u64(key);
    w.bytes(spec);
    w.u64(p.positions.size());
    w.u64(p.radii.size());
    for (const Vec3& x : p.positions) w.vec(x);
    for (double r : p.radii) w.f64(r);
    writeStats(w, p.stats);
    Writer out;
    out.raw(w.str());
    out.u64(fnv(w.str(), w.str().size()));
    return out.str();
}

/// The packing in a file's bytes, or nullopt when anything does not match.
std::optional<PackingResult> decode(const std::string& in, const std::string& spec,
                                    std::uint64_t key) {
    if (in.size() < kMagic.size() + 8) return std::nullopt;
    const std::size_t body = in.size() - 8;
    std::uint64_t stored = 0;
    for (int k = 0; k < 8; ++k)
        stored |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[body + k])) << (8 * k);
    if (stored != fnv(in, body)) return std::nullopt;
    Reader r(in, body);
    for (char c : kMagic)
        if (static_cast<char>(r.u8()) != c) return std::nullopt;
    if (r.u32() != kFormatVersion || r.u32() != kPackingAlgorithmVersion || r.u64() != key)
        return std::nullopt;
    if (r.bytes() != spec || !r.ok()) return std::nullopt;
    const std::uint64_t n = r.u64(), nr = r.u64();
    // 32 bytes per particle must fit in what is left (guards the allocation below).
    if (!r.ok() || n != nr || n > r.remaining() / 32) return std::nullopt;
    PackingResult p;
    p.positions.resize(n);
    p.radii.resize(n);
    for (Vec3& x : p.positions) x = r.vec();
    for (double& x : p.radii) x = r.f64();
    p.stats = readStats(r);
    if (!r.ok() || r.remaining() != 0 || p.stats.count != n) return std::nullopt;
    return p;
}

/// A temporary name no other writer (thread or process) uses at the same time.
std::filesystem::path temporaryFor(const std::filesystem::path& target) {
    static std::atomic<std::uint64_t> counter{0};
    std::ostringstream os;
    os << target.filename().string() << ".tmp." << ::getpid() << "."
       << std::hash<std::thread::id>{}(std::this_thread::get_id()) << "." << counter++;
    return target.parent_path() / os.str();
}

}  // namespace

std::uint64_t packingCacheKey(const PackingSpec& spec) {
    const std::string s = canonicalSpec(spec);
    return fnv(s, s.size());
}

PackingCache::PackingCache(std::filesystem::path dir) : m_dir(std::move(dir)) {
    if (m_dir.empty()) throw ParameterError("packing cache: the directory must not be empty");
    std::error_code ec;
    std::filesystem::create_directories(m_dir, ec);
    if (ec || !std::filesystem::is_directory(m_dir))
        throw ParameterError("packing cache: cannot create directory '" + m_dir.string() +
                             "': " + ec.message());
}

std::filesystem::path PackingCache::pathFor(const PackingSpec& spec) const {
    std::ostringstream os;
    os << "packing-" << std::hex;
    os.width(16);
    os.fill('0');
    os << packingCacheKey(spec) << ".bin";
    return m_dir / os.str();
}

std::optional<PackingResult> PackingCache::load(const PackingSpec& spec) const {
    const std::filesystem::path path = pathFor(spec);
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        m_last = Lookup::Miss;
        return std::nullopt;
    }
    const std::string in((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::string s = canonicalSpec(spec);
    std::optional<PackingResult> p = f.bad() ? std::nullopt : decode(in, s, fnv(s, s.size()));
    m_last = p ? Lookup::Hit : Lookup::Rejected;
    if (!p)
        detail::engineLog().warn("packing cache: '{}' failed validation; regenerating",
                                 path.string());
    return p;
}

void PackingCache::store(const PackingSpec& spec, const PackingResult& packing) const {
    const std::filesystem::path target = pathFor(spec);
    const std::filesystem::path tmp = temporaryFor(target);
    const std::string s = canonicalSpec(spec);
    const std::string bytes = encode(s, fnv(s, s.size()), packing);
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        f.close();
        if (!f) {
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw ParameterError("packing cache: cannot write '" + tmp.string() + "'");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw ParameterError("packing cache: cannot rename '" + tmp.string() + "' to '" +
                             target.string() + "': " + ec.message());
    }
}

PackingResult PackingCache::getOrGenerate(const PackingSpec& spec) {
    if (std::optional<PackingResult> p = load(spec)) {
        detail::engineLog().info("packing cache: {} particles from '{}'", p->positions.size(),
                                 pathFor(spec).string());
        return std::move(*p);
    }
    const Lookup found = m_last;
    PackingResult p = generatePacking(spec);
    try {
        store(spec, p);
    } catch (const ParameterError& e) {
        // The packing is correct either way; a read-only or full cache only costs time.
        detail::engineLog().warn("{}", e.what());
    }
    m_last = found;
    return p;
}

PackingResult generatePackingCached(const PackingSpec& spec, const std::string& dir) {
    if (dir.empty()) return generatePacking(spec);
    PackingCache cache(dir);
    return cache.getOrGenerate(spec);
}

}  // namespace agedem::engine
