#pragma once
/// Little binary streams for the checkpoint files (docs/checkpoints.md): fixed-width integers,
/// doubles as their bit patterns, length-prefixed vectors and strings. Every value is written
/// least significant byte first, so a file does not depend on the host's byte order; doubles
/// keep their exact bits, which is what makes a resumed run continue bit for bit.
///
/// A reader throws engine::ParameterError on a short or malformed stream ("checkpoint: ...");
/// the caller adds the file name.

#include <agedem/engine/Types.hpp>

#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

namespace agedem::engine {

class BinaryWriter {
  public:
    explicit BinaryWriter(std::ostream& os) : m_os(os) {}

    void u64(std::uint64_t v) {
        unsigned char b[8];
        for (int k = 0; k < 8; ++k) b[k] = static_cast<unsigned char>((v >> (8 * k)) & 0xffu);
        m_os.write(reinterpret_cast<const char*>(b), 8);
    }
    void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
    void f64(double v) {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        u64(bits);
    }
    void boolean(bool v) { u64(v ? 1u : 0u); }
    void vec3(const Vec3& v) {
        for (int d = 0; d < 3; ++d) f64(v[d]);
    }
    void text(const std::string& s) {
        u64(s.size());
        m_os.write(s.data(), static_cast<std::streamsize>(s.size()));
    }
    /// Any integral, enum, double or Vec3 element type.
    template <class T>
    void vector(const std::vector<T>& v) {
        u64(v.size());
        for (const T& x : v) item(x);
    }
    template <class T>
    void item(const T& x) {
        if constexpr (std::is_same_v<T, double>)
            f64(x);
        else if constexpr (std::is_same_v<T, Vec3>)
            vec3(x);
        else if constexpr (std::is_enum_v<T>)
            u64(static_cast<std::uint64_t>(x));
        else if constexpr (std::is_same_v<T, bool>)
            boolean(x);
        else if constexpr (std::is_signed_v<T>)
            i64(static_cast<std::int64_t>(x));
        else
            u64(static_cast<std::uint64_t>(x));
    }
    bool good() const { return m_os.good(); }

  private:
    std::ostream& m_os;
};

class BinaryReader {
  public:
    explicit BinaryReader(std::istream& is) : m_is(is) {}

    std::uint64_t u64() {
        unsigned char b[8];
        m_is.read(reinterpret_cast<char*>(b), 8);
        if (m_is.gcount() != 8) throw ParameterError("checkpoint: truncated");
        std::uint64_t v = 0;
        for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(b[k]) << (8 * k);
        return v;
    }
    std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
    double f64() {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
    }
    bool boolean() {
        const std::uint64_t v = u64();
        if (v > 1) throw ParameterError("checkpoint: malformed (a flag is not 0 or 1)");
        return v == 1;
    }
    Vec3 vec3() {
        Vec3 v;
        for (int d = 0; d < 3; ++d) v[d] = f64();
        return v;
    }
    std::string text() {
        const std::uint64_t n = length(1);
        std::string s(n, '\0');
        m_is.read(s.data(), static_cast<std::streamsize>(n));
        if (static_cast<std::uint64_t>(m_is.gcount()) != n)
            throw ParameterError("checkpoint: truncated");
        return s;
    }
    template <class T>
    std::vector<T> vector() {
        const std::uint64_t n = length(8);
        std::vector<T> v;
        v.reserve(n);
        for (std::uint64_t k = 0; k < n; ++k) v.push_back(item<T>());
        return v;
    }
    template <class T>
    T item() {
        if constexpr (std::is_same_v<T, double>)
            return f64();
        else if constexpr (std::is_same_v<T, Vec3>)
            return vec3();
        else if constexpr (std::is_enum_v<T>)
            return static_cast<T>(u64());
        else if constexpr (std::is_same_v<T, bool>)
            return boolean();
        else if constexpr (std::is_signed_v<T>)
            return static_cast<T>(i64());
        else
            return static_cast<T>(u64());
    }
    /// Throws unless the next value is `expected` (section tags, versions).
    void expect(std::uint64_t expected, const char* what) {
        if (u64() != expected) throw ParameterError(std::string("checkpoint: malformed ") + what);
    }

  private:
    /// A length prefix, refused when it could not fit in what is left of a sane file (a
    /// corrupt length must not allocate terabytes).
    std::uint64_t length(std::uint64_t bytesPerItem) {
        const std::uint64_t n = u64();
        if (n > (std::uint64_t{1} << 40) / bytesPerItem)
            throw ParameterError("checkpoint: malformed (impossible length)");
        return n;
    }
    std::istream& m_is;
};

}  // namespace agedem::engine
