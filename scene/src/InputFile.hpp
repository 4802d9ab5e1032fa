#pragma once
// Reading the small input files of `agedem sweep` and `agedem calibrate` (Sweep.cpp,
// Calibration.cpp): typed keys with the "FILE: KEY: message" errors of the scenario parser, and
// unknown keys rejected. Private to the scene library (toml++ stays out of the public headers).

#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace agedem::scene::detail {

inline std::string fileText(const std::filesystem::path& file, const char* what) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ScenarioError(file.string() + ": cannot open " + what);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline toml::table parseToml(const std::string& text, const std::filesystem::path& file) {
    try {
        return toml::parse(text, file.string());
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << file.string() << ":" << e.source().begin.line
           << ": malformed TOML: " << e.description();
        throw ScenarioError(os.str());
    }
}

inline std::string numberText(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

/// One table of an input file; every accessor records its key so rejectUnknown() can name the
/// rest.
class Keys {
  public:
    Keys(const toml::table& t, std::string prefix, std::filesystem::path file)
        : m_t(t), m_prefix(std::move(prefix)), m_file(std::move(file)) {}

    std::string path(const std::string& key) const {
        return m_prefix.empty() ? key : m_prefix + "." + key;
    }
    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw ScenarioError(m_file.string() + ": " + path(key) + ": " + what);
    }
    const toml::node* node(const std::string& key) {
        m_used.insert(key);
        return m_t.get(key);
    }
    bool has(const std::string& key) const { return m_t.contains(key); }

    std::optional<double> number(const std::string& key) {
        const toml::node* n = node(key);
        if (!n) return std::nullopt;
        double v = 0.0;
        if (auto d = n->value_exact<double>())
            v = *d;
        else if (auto i = n->value_exact<std::int64_t>())
            v = static_cast<double>(*i);
        else
            fail(key, "must be a number");
        if (!std::isfinite(v)) fail(key, "must be finite");
        return v;
    }
    double number(const std::string& key, double fallback) {
        return number(key).value_or(fallback);
    }
    double requiredNumber(const std::string& key) {
        const auto v = number(key);
        if (!v) fail(key, "missing");
        return *v;
    }
    std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                         std::int64_t hi) {
        const toml::node* n = node(key);
        if (!n) return fallback;
        auto v = n->value_exact<std::int64_t>();
        if (!v) fail(key, "must be an integer");
        if (*v < lo || *v > hi)
            fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                          std::to_string(*v));
        return *v;
    }
    std::optional<std::string> text(const std::string& key) {
        const toml::node* n = node(key);
        if (!n) return std::nullopt;
        auto v = n->value_exact<std::string>();
        if (!v) fail(key, "must be a string");
        return *v;
    }
    std::string text(const std::string& key, const std::string& fallback,
                     const std::set<std::string>& allowed = {}) {
        const std::string v = text(key).value_or(fallback);
        if (!allowed.empty() && !allowed.count(v)) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            fail(key, "must be one of " + list + ", got \"" + v + "\"");
        }
        return v;
    }
    bool boolean(const std::string& key, bool fallback) {
        const toml::node* n = node(key);
        if (!n) return fallback;
        auto v = n->value_exact<bool>();
        if (!v) fail(key, "must be true or false");
        return *v;
    }
    std::vector<double> numbers(const std::string& key) {
        const toml::node* n = node(key);
        std::vector<double> out;
        if (!n) return out;
        const toml::array* a = n->as_array();
        if (!a) fail(key, "must be an array of numbers");
        for (const auto& e : *a) {
            if (auto d = e.value_exact<double>())
                out.push_back(*d);
            else if (auto i = e.value_exact<std::int64_t>())
                out.push_back(static_cast<double>(*i));
            else
                fail(key, "must be an array of numbers");
            if (!std::isfinite(out.back())) fail(key, "must be finite numbers");
        }
        return out;
    }
    const toml::table* table(const std::string& key) {
        const toml::node* n = node(key);
        if (!n) return nullptr;
        if (!n->is_table()) fail(key, "must be a table");
        return n->as_table();
    }
    const toml::array* array(const std::string& key) {
        const toml::node* n = node(key);
        if (!n) return nullptr;
        if (!n->is_array()) fail(key, "must be an array");
        return n->as_array();
    }
    void rejectUnknown() const {
        for (const auto& [k, v] : m_t) {
            const std::string key(k.str());
            if (!m_used.count(key)) fail(key, "unknown key");
        }
    }
    const std::filesystem::path& file() const { return m_file; }

  private:
    const toml::table& m_t;
    std::string m_prefix;
    std::filesystem::path m_file;
    std::set<std::string> m_used;
};

/// An override value from a TOML node (integer, float, boolean, string, array of numbers).
inline OverrideValue overrideValue(const toml::node& n, const std::filesystem::path& file,
                                   const std::string& key) {
    if (auto v = n.value_exact<std::int64_t>()) return *v;
    if (auto v = n.value_exact<double>()) return *v;
    if (auto v = n.value_exact<bool>()) return *v;
    if (auto v = n.value_exact<std::string>()) return *v;
    if (const toml::array* a = n.as_array()) {
        std::vector<double> out;
        for (const auto& e : *a) {
            if (auto d = e.value_exact<double>())
                out.push_back(*d);
            else if (auto i = e.value_exact<std::int64_t>())
                out.push_back(static_cast<double>(*i));
            else
                throw ScenarioError(file.string() + ": " + key +
                                    ": an override must be a number, boolean, string or array "
                                    "of numbers");
        }
        return out;
    }
    throw ScenarioError(file.string() + ": " + key +
                        ": an override must be a number, boolean, string or array of numbers");
}

/// Leaves of a table as dotted keys: `{ corrosion = { beta2 = 25 } }` and
/// `{ "corrosion.beta2" = 25 }` both give ("corrosion.beta2", node).
inline void flatten(const toml::table& t, const std::string& prefix,
                    std::vector<std::pair<std::string, const toml::node*>>& out) {
    for (const auto& [k, v] : t) {
        const std::string key =
            prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        if (const toml::table* sub = v.as_table())
            flatten(*sub, key, out);
        else
            out.emplace_back(key, &v);
    }
}

/// A file named relative to the input file that names it (absolute paths as given).
inline std::filesystem::path besideFile(const std::filesystem::path& inputFile,
                                        const std::string& name) {
    const std::filesystem::path p(name);
    return p.is_absolute() ? p : inputFile.parent_path() / p;
}

}  // namespace agedem::scene::detail
