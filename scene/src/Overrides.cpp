// Dotted-key overrides of a scenario file (Overrides.hpp; docs/calibration.md, "Overrides").
// The overrides are applied to the parsed TOML and the result is written back as TOML text for
// parseScenarioText: toml++ writes every float with 17 significant digits, so the values the
// base file did not override reach the parser unchanged to the bit.
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioParser.hpp>

#include <toml++/toml.h>

#include <charconv>
#include <fstream>
#include <sstream>

namespace agedem::scene {

namespace {

std::string doubleText(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
    std::string s(buf, r.ptr);
    // A TOML float needs a '.', an exponent or inf/nan, else it would read back as an integer.
    if (s.find_first_of(".eEin") == std::string::npos) s += ".0";
    return s;
}

std::vector<std::string> splitKey(const std::string& key) {
    std::vector<std::string> parts;
    std::string part;
    for (char c : key) {
        if (c == '.') {
            parts.push_back(part);
            part.clear();
        } else {
            part += c;
        }
    }
    parts.push_back(part);
    return parts;
}

void assign(toml::table& t, const std::string& key, const OverrideValue& v) {
    std::visit(
        [&](const auto& x) {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, std::vector<double>>) {
                toml::array a;
                for (double e : x) a.push_back(e);
                t.insert_or_assign(key, std::move(a));
            } else {
                t.insert_or_assign(key, x);
            }
        },
        v);
}

}  // namespace

std::string toText(const OverrideValue& v) {
    return std::visit(
        [](const auto& x) -> std::string {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, std::int64_t>) {
                return std::to_string(x);
            } else if constexpr (std::is_same_v<T, double>) {
                return doubleText(x);
            } else if constexpr (std::is_same_v<T, bool>) {
                return x ? "true" : "false";
            } else if constexpr (std::is_same_v<T, std::string>) {
                return "\"" + x + "\"";
            } else {
                std::string s = "[";
                for (std::size_t k = 0; k < x.size(); ++k) s += (k ? ", " : "") + doubleText(x[k]);
                return s + "]";
            }
        },
        v);
}

std::string describe(const std::vector<Override>& overrides) {
    std::string s;
    for (const Override& o : overrides)
        s += (s.empty() ? "" : "; ") + o.key + "=" + toText(o.value);
    return s;
}

SceneSource readSceneSource(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ScenarioError(file.string() + ": cannot open scenario file");
    std::ostringstream ss;
    ss << in.rdbuf();
    return {file, ss.str()};
}

std::string applyOverrides(const SceneSource& base, const std::vector<Override>& overrides,
                           const std::string& context) {
    if (overrides.empty()) return base.text;  // the base file exactly as written
    toml::table root;
    try {
        root = toml::parse(base.text, base.file.string());
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << base.file.string() << ":" << e.source().begin.line
           << ": malformed TOML: " << e.description();
        throw ScenarioError(os.str());
    }
    for (const Override& o : overrides) {
        const std::vector<std::string> parts = splitKey(o.key);
        for (const std::string& p : parts)
            if (p.empty()) throw ScenarioError(context + ": " + o.key + ": empty key part");
        toml::table* t = &root;
        std::string walked;
        for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
            walked += (k ? "." : "") + parts[k];
            toml::node* n = t->get(parts[k]);
            if (!n) {
                t->insert(parts[k], toml::table{});
                n = t->get(parts[k]);
            }
            if (!n->is_table())
                throw ScenarioError(context + ": " + o.key + ": " + walked + " is not a table in " +
                                    base.file.string());
            t = n->as_table();
        }
        assign(*t, parts.back(), o.value);
    }
    std::ostringstream os;
    os << root;
    return os.str();
}

ScenarioSpec sceneWithOverrides(const SceneSource& base, const std::vector<Override>& overrides,
                                const std::string& context) {
    const std::string text = applyOverrides(base, overrides, context);
    try {
        return parseScenarioText(text, base.file);
    } catch (const ScenarioError& e) {
        if (overrides.empty()) throw;  // the base file itself is wrong: its own message
        throw ScenarioError(context + ": " + e.what());
    }
}

}  // namespace agedem::scene
