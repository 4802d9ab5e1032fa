#include <agedem/engine/Types.hpp>
#include <agedem/scene/ScenarioParser.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace agedem::scene {

namespace {

constexpr std::int64_t kSchemaVersion = 1;

/// Reads one TOML table, remembering which keys were used so that the rest can be rejected as
/// unknown. Every error names the file and the dotted key.
class TableReader {
  public:
    TableReader(const toml::table& t, std::string prefix, const std::filesystem::path& file)
        : m_table(t), m_prefix(std::move(prefix)), m_file(file) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw ScenarioError(m_file.string() + ": " + path(key) + ": " + what);
    }
    /// "FILE: KEY: what, got v", worded by engine::rejection like every other rejected value.
    template <typename T>
    [[noreturn]] void reject(const std::string& key, const std::string& what, T v) const {
        throw ScenarioError(m_file.string() + ": " + engine::rejection(path(key), what, v));
    }
    std::string path(const std::string& key) const {
        return m_prefix.empty() ? key : m_prefix + "." + key;
    }
    bool has(const std::string& key) const { return m_table.contains(key); }

    double number(const std::string& key, double fallback) {
        m_used.insert(key);
        const toml::node* n = m_table.get(key);
        if (!n) return fallback;
        if (auto v = n->value_exact<double>()) return check(key, *v);
        if (auto v = n->value_exact<std::int64_t>()) return check(key, static_cast<double>(*v));
        fail(key, "must be a number");
    }
    double positive(const std::string& key, double fallback) {
        const double v = number(key, fallback);
        if (!(v > 0.0)) reject(key, "must be > 0", v);
        return v;
    }
    /// A positive number, or nothing when the key is absent.
    std::optional<double> optionalPositive(const std::string& key) {
        if (!has(key)) {
            m_used.insert(key);
            return std::nullopt;
        }
        return positive(key, 0.0);
    }
    double nonNegative(const std::string& key, double fallback) {
        const double v = number(key, fallback);
        if (!(v >= 0.0)) reject(key, "must be >= 0", v);
        return v;
    }
    double inRange(const std::string& key, double fallback, double lo, double hi, bool loOpen,
                   bool hiOpen) {
        const double v = number(key, fallback);
        const bool ok = (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
        if (!ok)
            reject(key,
                   "must be in " + std::string(loOpen ? "(" : "[") + str(lo) + ", " + str(hi) +
                       (hiOpen ? ")" : "]"),
                   v);
        return v;
    }
    std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                         std::int64_t hi) {
        m_used.insert(key);
        const toml::node* n = m_table.get(key);
        if (!n) return fallback;
        auto v = n->value_exact<std::int64_t>();
        if (!v) fail(key, "must be an integer");
        if (*v < lo || *v > hi)
            reject(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", *v);
        return *v;
    }
    std::string text(const std::string& key, const std::string& fallback,
                     const std::set<std::string>& allowed = {}) {
        m_used.insert(key);
        const toml::node* n = m_table.get(key);
        if (!n) return fallback;
        auto v = n->value_exact<std::string>();
        if (!v) fail(key, "must be a string");
        if (!allowed.empty() && !allowed.count(*v)) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            fail(key, "must be one of " + list + ", got \"" + *v + "\"");
        }
        return *v;
    }
    bool boolean(const std::string& key, bool fallback) {
        m_used.insert(key);
        const toml::node* n = m_table.get(key);
        if (!n) return fallback;
        auto v = n->value_exact<bool>();
        if (!v) fail(key, "must be true or false");
        return *v;
    }
    std::vector<double> numbers(const std::string& key) {
        m_used.insert(key);
        std::vector<double> out;
        const toml::node* n = m_table.get(key);
        if (!n) return out;
        const toml::array* a = n->as_array();
        if (!a) fail(key, "must be an array of numbers");
        for (const auto& e : *a) {
            if (auto v = e.value_exact<double>())
                out.push_back(*v);
            else if (auto w = e.value_exact<std::int64_t>())
                out.push_back(static_cast<double>(*w));
            else
                fail(key, "must be an array of numbers");
        }
        return out;
    }
    /// A sub-table, or nullptr when absent (a non-table value is an error).
    const toml::table* subtable(const std::string& key) {
        m_used.insert(key);
        const toml::node* n = m_table.get(key);
        if (!n) return nullptr;
        if (!n->is_table()) fail(key, "must be a table");
        return n->as_table();
    }
    void rejectUnknown() const {
        for (const auto& [k, v] : m_table) {
            const std::string key(k.str());
            if (!m_used.count(key)) fail(key, "unknown key");
        }
    }

  private:
    double check(const std::string& key, double v) const {
        if (!std::isfinite(v)) fail(key, "must be finite");
        return v;
    }
    static std::string str(double v) {
        std::ostringstream os;
        os << v;
        return os.str();
    }
    const toml::table& m_table;
    std::string m_prefix;
    const std::filesystem::path& m_file;
    std::set<std::string> m_used;
};

void parseGeometry(TableReader& r, GeometrySpec& g) {
    const std::string shape = r.text("shape", "cylinder", {"cylinder", "box", "hemisphere"});
    g.shape = shape == "box"          ? Shape::Box
              : shape == "hemisphere" ? Shape::Hemisphere
                                      : Shape::Cylinder;
    g.radius = r.positive("radius", g.radius);
    g.height = r.positive("height", g.height);
    g.size = r.numbers("size");
    if (g.shape == Shape::Box) {
        if (g.size.size() != 3) r.fail("size", "a box needs size = [x, y, z] in m");
        for (double s : g.size)
            if (!(s > 0.0)) r.fail("size", "every edge must be > 0");
    }
    g.count = static_cast<std::size_t>(r.integer("count", 0, 0, 5'000'000));
    g.porosity = r.inRange("porosity", g.porosity, 0.0, 1.0, true, true);
    g.particleRadius = r.positive("particle_radius", g.particleRadius);
    g.radiusSpread = r.inRange("radius_spread", g.radiusSpread, 0.0, 1.0, false, true);
    g.radiusNear = r.optionalPositive("radius_near");
    g.radiusFar = r.optionalPositive("radius_far");
    g.gradingLength = r.optionalPositive("grading_length");
    if (g.radiusNear.has_value() != g.radiusFar.has_value())
        r.fail("radius_near", "radius_near and radius_far go together");
    g.density = r.positive("density", g.density);
    g.packingCache = r.text("packing_cache", "");
    r.rejectUnknown();
}

void parseHertz(TableReader& r, HertzSpec& h) {
    h.grainRadius = r.positive("grain_radius", h.grainRadius);
    h.grainYoungsModulus = r.positive("grain_youngs_modulus", h.grainYoungsModulus);
    h.grainPoisson = r.inRange("grain_poisson", h.grainPoisson, -1.0, 0.5, true, false);
    h.platenYoungsModulus = r.positive("platen_youngs_modulus", h.platenYoungsModulus);
    h.platenPoisson = r.inRange("platen_poisson", h.platenPoisson, -1.0, 0.5, true, false);
    r.rejectUnknown();
}

void parseLateral(TableReader& r, LateralSpec& l) {
    if (!r.has("stress")) r.fail("stress", "missing (Pa, compression-positive)");
    l.stress = r.number("stress", 0.0);
    l.shellDepth = r.nonNegative("shell_depth", l.shellDepth);
    r.rejectUnknown();
}

void parseBase(TableReader& r, BaseSpec& b) {
    if (r.has("friction")) b.friction = r.nonNegative("friction", 0.0);
    r.rejectUnknown();
}

void parseBonds(TableReader& r, BondSpec& b) {
    b.youngsModulus = r.positive("youngs_modulus", b.youngsModulus);
    b.stiffnessRatio = r.positive("stiffness_ratio", b.stiffnessRatio);
    b.radiusMultiplier = r.positive("radius_multiplier", b.radiusMultiplier);
    b.tensileStrength = r.positive("tensile_strength", b.tensileStrength);
    b.tensileStrengthSd = r.nonNegative("tensile_strength_sd", b.tensileStrengthSd);
    b.shearStrength = r.positive("shear_strength", b.shearStrength);
    b.shearStrengthSd = r.nonNegative("shear_strength_sd", b.shearStrengthSd);
    r.rejectUnknown();
}

void parseContacts(TableReader& r, ContactSpec& c) {
    c.youngsModulus = r.positive("youngs_modulus", c.youngsModulus);
    c.stiffnessRatio = r.positive("stiffness_ratio", c.stiffnessRatio);
    c.friction = r.nonNegative("friction", c.friction);
    r.rejectUnknown();
}

void parseSurface(TableReader& r, SurfaceSpec& s) {
    s.rms = r.positive("rms", s.rms);
    s.hurst = r.inRange("hurst", s.hurst, 0.0, 1.0, true, false);
    s.rollOff = r.positive("rolloff", s.rollOff);
    s.shortCutoff = r.nonNegative("qs", s.shortCutoff);
    s.grid = static_cast<int>(r.integer("grid", s.grid, 8, 8192));
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, INT64_MAX));
    s.wholeParticleRule = r.text("rule", "centre", {"centre", "whole"}) == "whole";
    s.datumDepth = r.positive("datum_depth", s.datumDepth);
    r.rejectUnknown();
}

void parsePlaten(TableReader& r, PlatenSpec& p) {
    p.force = r.positive("force", p.force);
    p.mode = r.text("mode", "dynamic", {"dynamic", "pfc"}) == "pfc" ? engine::ServoMode::Pfc
                                                                    : engine::ServoMode::Dynamic;
    p.gain = r.inRange("gain", p.gain, 0.0, 1.0, true, false);
    p.maxSpeedFraction = r.positive("max_speed_fraction", p.maxSpeedFraction);
    p.tolerance = r.positive("tolerance", p.tolerance);
    if (r.has("friction")) p.friction = r.nonNegative("friction", 0.0);
    r.rejectUnknown();
}

void parseRelax(TableReader& r, engine::RelaxSettings& s, engine::Damping& damping) {
    s.ratio = r.inRange("ratio", s.ratio, 0.0, 1.0, true, true);
    s.maxCycles = r.integer("max_cycles", s.maxCycles, 1, 100'000'000);
    s.checkInterval = r.integer("check_interval", 50, 1, 100'000);
    s.kind = r.text("kind", "mean", {"mean", "max"}) == "max" ? engine::RatioKind::Max
                                                              : engine::RatioKind::Mean;
    s.method = r.text("method", "damped", {"damped", "implicit"}) == "implicit"
                   ? engine::EquilibriumMethod::Implicit
                   : engine::EquilibriumMethod::DampedRelaxation;
    const std::string d = r.text("damping", "local", {"local", "fire", "adaptive-viscous"});
    damping = d == "fire"               ? engine::Damping::Fire
              : d == "adaptive-viscous" ? engine::Damping::AdaptiveViscous
                                        : engine::Damping::Local;
    r.rejectUnknown();
}

void parseCorrosion(TableReader& r, corrosion::CorrosionLaw& law) {
    law.beta1 = r.positive("beta1", law.beta1);
    law.beta2 = r.nonNegative("beta2", law.beta2);
    law.activationStress = r.number("activation_stress", law.activationStress);
    law.allowNegativeActivation = r.boolean("allow_negative_activation", false);
    if (law.activationStress < 0.0 && !law.allowNegativeActivation)
        r.reject("activation_stress",
                 "must be >= 0 Pa (a negative value corrodes bonds in compression; set "
                 "allow_negative_activation = true to ask for it)",
                 law.activationStress);
    law.implosionFraction =
        r.inRange("implosion_fraction", law.implosionFraction, 0.0, 1.0, true, true);
    r.rejectUnknown();
}

void parseClock(TableReader& r, corrosion::ClockSettings& c) {
    c.kind = r.text("kind", "event", {"event", "stepped"}) == "stepped"
                 ? corrosion::ClockKind::Stepped
                 : corrosion::ClockKind::Event;
    c.endTime = r.positive("end_time", 86400.0);
    c.stopConvergence = r.optionalPositive("stop_convergence").value_or(0.0);
    auto& ev = c.event;
    // 1e-6: the CVODE error is then far below the load model's (measured on the quick contact
    // disk: 1e-8 -> 1e-6 halves the CVODE steps and leaves the max convergence error at 0.5 %).
    ev.integrator.relTol = r.inRange("rel_tol", 1e-6, 0.0, 1.0, true, true);
    const std::string model = r.text("load_model", "redistribution",
                                     {"frozen-deformation", "frozen-load", "redistribution"});
    ev.loadModel = model == "frozen-load"      ? corrosion::LoadModelKind::FrozenLoad
                   : model == "redistribution" ? corrosion::LoadModelKind::LearnedRedistribution
                                               : corrosion::LoadModelKind::FrozenDeformation;
    // Default trigger: 0.25 with the learned redistribution, 0.02 with a frozen model (each
    // within 1 % of the reference on scenarios/quick/contact-disk.toml, README).
    const double epsDefault =
        ev.loadModel == corrosion::LoadModelKind::LearnedRedistribution ? 0.25 : 0.02;
    ev.integrator.reequilibrationFraction = r.inRange("eps", epsDefault, 0.0, 1.0, false, true);
    ev.relaxAfterImplosion = r.boolean("relax_after_implosion", ev.relaxAfterImplosion);
    ev.failureWindow = r.inRange("failure_window", ev.failureWindow, 0.0, 1.0, false, true);
    ev.predictOutputs = r.boolean("predict_outputs", ev.predictOutputs);
    ev.keepLearnedAfterBreak = r.boolean("keep_learned_after_break", ev.keepLearnedAfterBreak);
    ev.learningFraction =
        r.inRange("learning_fraction", ev.learningFraction, 0.0, 1.0, true, false);
    if (const auto step = r.optionalPositive("step")) {  // fixed step; absent = PSC automatic
        c.stepped.automatic = false;
        c.stepped.fixedStep = *step;
    }
    c.stepped.autoFraction =
        r.inRange("auto_fraction", c.stepped.autoFraction, 0.0, 1.0, true, false);
    c.stepped.doublingInterval =
        static_cast<int>(r.integer("doubling_interval", c.stepped.doublingInterval, 1, 1000));
    c.stepped.relaxBlock = r.integer("relax_block", c.stepped.relaxBlock, 0, 1'000'000);
    r.rejectUnknown();
}

void parseOutput(TableReader& r, OutputSpec& o, const std::filesystem::path& file) {
    o.dir = r.text("dir", "out/" + file.stem().string());
    o.firstTime = r.positive("first_time", o.firstTime);
    o.count = static_cast<int>(r.integer("count", o.count, 1, 100000));
    o.times = r.numbers("times");
    for (std::size_t k = 0; k < o.times.size(); ++k) {
        if (!(o.times[k] > 0.0)) r.fail("times", "every output time must be > 0 s");
        if (k > 0 && !(o.times[k] > o.times[k - 1]))
            r.fail("times", "output times must be strictly increasing");
    }
    o.paraview = r.boolean("paraview", o.paraview);
    o.checkpointInterval = r.optionalPositive("checkpoint_interval").value_or(0.0);  // wall s
    r.rejectUnknown();
}

}  // namespace

void setOutputTimes(ScenarioSpec& spec) {
    const std::string file = spec.file.string();
    if (spec.output.firstTime >= spec.clock.endTime && spec.corrosion)
        throw ScenarioError(file + ": output.first_time: must be < clock.end_time");
    spec.clock.outputTimes = logSpacedTimes(spec.output.firstTime, spec.clock.endTime,
                                            spec.corrosion ? spec.output.count : 1);
    if (spec.output.times.empty() || !spec.corrosion) return;
    if (spec.output.times.back() > spec.clock.endTime)
        throw ScenarioError(file + ": output.times: every time must be <= clock.end_time");
    auto& t = spec.clock.outputTimes;
    t.insert(t.end(), spec.output.times.begin(), spec.output.times.end());
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
}

double hertzContactRadius(const HertzSpec& h, double force) {
    // Paper Eqs. 2-3.
    const double invE = (1.0 - h.grainPoisson * h.grainPoisson) / h.grainYoungsModulus +
                        (1.0 - h.platenPoisson * h.platenPoisson) / h.platenYoungsModulus;
    return std::cbrt(3.0 * force * h.grainRadius * invE / 4.0);
}

std::vector<double> logSpacedTimes(double first, double end, int count) {
    std::vector<double> t;
    if (count <= 1 || first >= end) return {end};
    const double a = std::log(first), b = std::log(end);
    for (int k = 0; k < count; ++k) t.push_back(std::exp(a + (b - a) * k / (count - 1)));
    t.back() = end;
    return t;
}

ScenarioSpec parseScenarioText(std::string_view text, const std::filesystem::path& file) {
    toml::table root;
    try {
        root = toml::parse(text, file.string());
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << file.string() << ":" << e.source().begin.line
           << ": malformed TOML: " << e.description();
        throw ScenarioError(os.str());
    }
    ScenarioSpec spec;
    spec.file = file;
    TableReader top(root, "", file);
    const auto version = top.integer("schema_version", -1, -1, 1000);
    if (version == -1) top.fail("schema_version", "missing (this agedem reads schema_version = 1)");
    if (version != kSchemaVersion)
        top.fail("schema_version",
                 "unsupported version " + std::to_string(version) + " (this agedem reads 1)");
    spec.name = top.text("name", file.stem().string());
    top.text("description", "");
    spec.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0, INT64_MAX));
    spec.threads = static_cast<int>(top.integer("threads", 0, 0, 256));

    auto section = [&](const std::string& key, auto&& fn, bool required) {
        const toml::table* t = top.subtable(key);
        if (!t) {
            if (required) top.fail(key, "missing table [" + key + "]");
            return false;
        }
        TableReader r(*t, key, file);
        fn(r);
        return true;
    };
    section(
        "geometry", [&](TableReader& r) { parseGeometry(r, spec.geometry); }, true);
    section(
        "bonds", [&](TableReader& r) { parseBonds(r, spec.bonds); }, true);
    ContactSpec contacts;
    if (section(
            "contacts", [&](TableReader& r) { parseContacts(r, contacts); }, false))
        spec.contacts = contacts;
    SurfaceSpec surf;
    if (section(
            "surface", [&](TableReader& r) { parseSurface(r, surf); }, false))
        spec.surface = surf;
    section(
        "platen", [&](TableReader& r) { parsePlaten(r, spec.platen); }, true);
    section(
        "base", [&](TableReader& r) { parseBase(r, spec.base); }, false);
    LateralSpec lateral;
    if (section(
            "lateral", [&](TableReader& r) { parseLateral(r, lateral); }, false))
        spec.lateral = lateral;
    HertzSpec hertz;
    if (section(
            "hertz", [&](TableReader& r) { parseHertz(r, hertz); }, false)) {
        // The nominal contact radius follows from the platen force (paper Eq. 2).
        const toml::table* g = top.subtable("geometry");
        if (g && g->contains("radius"))
            top.fail("hertz", "give geometry.radius or [hertz], not both");
        spec.geometry.hertz = hertz;
        spec.geometry.radius = hertzContactRadius(hertz, spec.platen.force);
    }
    spec.relax.checkInterval = 50;
    section(
        "relax", [&](TableReader& r) { parseRelax(r, spec.relax, spec.damping); }, false);
    corrosion::CorrosionLaw law;
    if (section(
            "corrosion", [&](TableReader& r) { parseCorrosion(r, law); }, false))
        spec.corrosion = law;
    const bool hasClock = section(
        "clock", [&](TableReader& r) { parseClock(r, spec.clock); }, false);
    if (hasClock && !spec.corrosion)
        top.fail("clock", "a [clock] needs a [corrosion] table (nothing else moves time)");
    if (!hasClock) spec.clock.endTime = 1.0;
    spec.output.dir = "out/" + file.stem().string();
    section(
        "output", [&](TableReader& r) { parseOutput(r, spec.output, file); }, false);
    top.rejectUnknown();

    if (spec.lateral && spec.geometry.shape != Shape::Cylinder)
        top.fail("lateral", "a lateral pressure needs a cylinder (the disk's side)");
    if (spec.geometry.hertz && spec.geometry.shape != Shape::Cylinder)
        top.fail("hertz", "the Hertz radius sizes a cylinder (the nominal-contact disk)");
    if (spec.surface && spec.geometry.shape == Shape::Hemisphere)
        throw ScenarioError(file.string() + ": surface: carving applies to a cylinder or box top");
    if (spec.surface && spec.surface->datumDepth >= spec.geometry.height &&
        spec.geometry.shape == Shape::Cylinder)
        throw ScenarioError(file.string() +
                            ": surface.datum_depth: must be less than geometry.height");
    setOutputTimes(spec);
    spec.clock.relax = spec.relax;  // the clocks relax with the scene's criterion
    try {
        if (spec.corrosion) spec.corrosion->validate();
        if (spec.corrosion) spec.clock.validate();
    } catch (const std::exception& e) {
        throw ScenarioError(file.string() + ": " + e.what());
    }
    return spec;  // relative output directories are relative to the working directory
}

ScenarioSpec parseScenarioFile(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ScenarioError(file.string() + ": cannot open scenario file");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parseScenarioText(ss.str(), file);
}

}  // namespace agedem::scene
