#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/Snapshots.hpp>

#include "InputFile.hpp"
#include "Log.hpp"
#include "SummaryJson.hpp"

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

namespace agedem::scene {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kSchemaVersion = 1;
constexpr double kDay = 86400.0;  // s

std::string readText(const fs::path& path) {
    return detail::fileText(path, "scenario file");
}

using detail::parseToml;

void applySettings(ScenarioSpec& s, const GrainTestSettings& o, const fs::path& outDir) {
    if (o.endTime) s.clock.endTime = *o.endTime;
    if (o.kind) s.clock.kind = *o.kind;
    if (o.firstTime) s.output.firstTime = *o.firstTime;
    if (o.count) s.output.count = *o.count;
    if (o.times) s.output.times = *o.times;
    if (o.paraview) s.output.paraview = *o.paraview;
    if (o.checkpointInterval) s.output.checkpointInterval = *o.checkpointInterval;
    s.output.dir = outDir;
    setOutputTimes(s);
    try {
        s.clock.validate();
    } catch (const std::exception& e) {
        throw ScenarioError(s.file.string() + ": " + e.what());
    }
}

/// A grain-test component creeps: it needs the corrosion law.
void requireCorrosion(const ScenarioSpec& s) {
    if (!s.corrosion)
        throw ScenarioError(s.file.string() +
                            ": corrosion: a grain-test component needs [corrosion] (its creep)");
}

/// Calls row(cell) for every data row of a component's CSV output, where cell(name) is that
/// row's text in the named column (a ScenarioError naming the file if there is none).
template <class Row>
void forEachCsvRow(const fs::path& path, Row row) {
    std::ifstream in(path);
    if (!in) throw ScenarioError(path.string() + ": cannot open component output");
    std::string line;
    std::vector<std::string> header;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) cells.push_back(cell);
        if (header.empty()) {
            header = cells;
            continue;
        }
        row([&](const std::string& name) -> const std::string& {
            for (std::size_t k = 0; k < header.size() && k < cells.size(); ++k)
                if (header[k] == name) return cells[k];
            throw ScenarioError(path.string() + ": no column " + name);
        });
    }
}

std::vector<corrosion::ConvergenceSample> readConvergenceCsv(const fs::path& path) {
    std::vector<corrosion::ConvergenceSample> out;
    forEachCsvRow(path, [&](const auto& cell) {
        const auto col = [&](const std::string& name) { return std::stod(cell(name)); };
        corrosion::ConvergenceSample s;
        s.time = col("time_s");
        s.convergence = col("convergence_m");
        s.platenForce = col("platen_force_N");
        s.failures = static_cast<std::size_t>(col("failures"));
        s.activeBonds = static_cast<std::size_t>(col("active_bonds"));
        s.platenContacts = static_cast<std::size_t>(col("contact_points"));
        for (std::size_t c = 0; c < s.failuresByCause.size(); ++c)
            s.failuresByCause[c] = static_cast<std::size_t>(col(
                "failures_" + std::string(engine::toString(static_cast<engine::FailureCause>(c)))));
        out.push_back(s);
    });
    return out;
}

/// failures.csv back into the failures it lists (as ScenarioRunner writes them).
std::vector<engine::BondFailure> readFailuresCsv(const fs::path& path) {
    std::vector<engine::BondFailure> out;
    forEachCsvRow(path, [&](const auto& cell) {
        const auto col = [&](const std::string& name) { return std::stod(cell(name)); };
        engine::BondFailure f;
        f.bond = std::stoll(cell("bond"));
        f.particle1 = std::stoll(cell("particle1"));
        f.particle2 = std::stoll(cell("particle2"));
        f.time = col("time_s");
        std::size_t c = 0;
        while (c < engine::kFailureCauseCount &&
               engine::toString(static_cast<engine::FailureCause>(c)) != cell("cause"))
            ++c;
        if (c == engine::kFailureCauseCount)
            throw ScenarioError(path.string() + ": unknown cause " + cell("cause"));
        f.cause = static_cast<engine::FailureCause>(c);
        f.sigma = col("sigma_Pa");
        f.tau = col("tau_Pa");
        f.radius = col("radius_m");
        f.initialRadius = 0.5 * col("initial_diameter_m");
        f.position = engine::Vec3(col("x_m"), col("y_m"), col("z_m"));
        out.push_back(f);
    });
    return out;
}

nlohmann::json readJson(const fs::path& path) {
    std::ifstream in(path);
    if (!in) throw ScenarioError(path.string() + ": cannot open component output");
    try {
        return nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        throw ScenarioError(path.string() + ": " + e.what());
    }
}

/// Runs one component with its snapshots; returns the result.
RunResult runComponent(const ScenarioSpec& spec, RunHooks hooks) {
    hooks.observerFor = [](const ScenarioSpec& s) { return snapshotObserver(s); };
    RunResult r = runSceneWithCheckpoints(spec, hooks);
    writeRunOutputs(spec, r, spec.output.dir);
    if (r.clock.completed) removeCheckpoint(spec.output.dir);
    return r;
}

}  // namespace

bool isGrainTestFile(const fs::path& path) {
    const toml::table t = parseToml(readText(path), path);
    return t.contains("components");
}

GrainTestSpec parseGrainTestFile(const fs::path& path) {
    return parseGrainTestText(readText(path), path);
}

GrainTestSpec parseGrainTestText(const std::string& text, const fs::path& file) {
    const toml::table root = parseToml(text, file);
    GrainTestSpec g;
    g.file = file;
    g.text = text;
    detail::Keys top(root, "", file);
    const auto version = top.integer("schema_version", -1, -1, 1000);
    if (version == -1) top.fail("schema_version", "missing (this agedem reads schema_version = 1)");
    if (version != kSchemaVersion)
        top.fail("schema_version", "unsupported version " + std::to_string(version));
    g.name = top.text("name", file.stem().string());
    top.text("description", "");
    g.test = top.text("test", "");
    const toml::table* comp = top.table("components");
    if (!comp) top.fail("components", "must be a table naming halfgrain and contact");
    detail::Keys c(*comp, "components", file);
    const fs::path base = file.parent_path();
    for (const char* key : {"halfgrain", "contact"}) {
        const auto v = c.text(key);
        if (!v) c.fail(key, "missing (a scene file path)");
        const fs::path p = base / *v;
        if (!fs::exists(p)) c.fail(key, "no such file " + p.string());
        (std::string(key) == "halfgrain" ? g.halfGrainFile : g.contactFile) = p;
    }
    g.concurrent = c.boolean("concurrent", true);
    if (c.has("seed"))
        g.settings.seed = static_cast<std::uint64_t>(
            c.integer("seed", 0, 0, std::numeric_limits<std::int64_t>::max()));
    c.rejectUnknown();

    GrainTestSettings& o = g.settings;
    if (const toml::table* t = top.table("clock")) {
        detail::Keys k(*t, "clock", file);
        o.endTime = k.number("end_time");
        if (o.endTime && !(*o.endTime > 0.0)) k.fail("end_time", "must be > 0 s");
        if (const auto kind = k.text("kind")) {
            if (*kind != "event" && *kind != "stepped")
                k.fail("kind", "must be one of \"event\", \"stepped\"");
            o.kind = *kind == "event" ? corrosion::ClockKind::Event : corrosion::ClockKind::Stepped;
        }
        k.rejectUnknown();
    }
    g.outDir = "out/" + file.stem().string();
    if (const toml::table* t = top.table("output")) {
        detail::Keys k(*t, "output", file);
        if (const auto d = k.text("dir")) g.outDir = *d;
        o.firstTime = k.number("first_time");
        if (o.firstTime && !(*o.firstTime > 0.0)) k.fail("first_time", "must be > 0 s");
        if (k.has("count")) o.count = static_cast<int>(k.integer("count", 1, 1, 100000));
        if (k.has("times")) {
            o.times = k.numbers("times");
            const std::vector<double>& list = *o.times;
            for (std::size_t i = 0; i < list.size(); ++i)
                if (!(list[i] > 0.0) || (i > 0 && !(list[i] > list[i - 1])))
                    k.fail("times", "must be > 0 s and strictly increasing");
        }
        if (k.has("paraview")) o.paraview = k.boolean("paraview", false);
        o.checkpointInterval = k.number("checkpoint_interval");
        if (o.checkpointInterval && !(*o.checkpointInterval > 0.0))
            k.fail("checkpoint_interval", "must be > 0 s of wall time");
        k.rejectUnknown();
    }
    if (const toml::table* t = top.table("measured")) {
        detail::Keys k(*t, "measured", file);
        k.text("source");
        const std::vector<double> days = k.numbers("days");
        const std::vector<double> nm = k.numbers("convergence_nm");
        if (days.size() != nm.size())
            k.fail("convergence_nm", "needs one value per measured.days entry");
        for (std::size_t i = 0; i < days.size(); ++i) {
            if (!(days[i] > 0.0)) k.fail("days", "must be > 0");
            g.measured.push_back({days[i] * kDay, nm[i] * 1e-9});
        }
        k.rejectUnknown();
    }
    top.rejectUnknown();
    g.halfGrain = parseScenarioFile(g.halfGrainFile);
    g.contact = parseScenarioFile(g.contactFile);
    // One microstructure seed for both (packings and strengths; a surface keeps its own
    // [surface] seed): the seed variants of a test in a sweep (docs/calibration.md, "Sweeps of
    // grain tests").
    if (g.settings.seed) g.halfGrain.seed = g.contact.seed = *g.settings.seed;
    requireCorrosion(g.halfGrain);
    requireCorrosion(g.contact);
    applySettings(g.halfGrain, o, g.outDir / "halfgrain");
    applySettings(g.contact, o, g.outDir / "contact");
    if (g.halfGrain.clock.outputTimes != g.contact.clock.outputTimes ||
        g.halfGrain.clock.endTime != g.contact.clock.endTime)
        top.fail("output",
                 "the components must sample the same times: set clock.end_time and the output "
                 "times in the test file");
    return g;
}

ScenarioSpec grainTestComponent(const GrainTestSpec& test, GrainComponent which,
                                const std::vector<Override>& overrides, const std::string& context,
                                const fs::path& outDir) {
    // The test's seed first, so that a seed among the overrides (a calibration trial's) wins.
    std::vector<Override> all;
    if (test.settings.seed) all.push_back({"seed", static_cast<std::int64_t>(*test.settings.seed)});
    all.insert(all.end(), overrides.begin(), overrides.end());
    ScenarioSpec s = sceneWithOverrides(readSceneSource(test.componentFile(which)), all, context);
    requireCorrosion(s);
    applySettings(s, test.settings, outDir);
    return s;
}

std::vector<GrainSample> composeGrain(const std::vector<corrosion::ConvergenceSample>& half,
                                      double halfForce,
                                      const std::vector<corrosion::ConvergenceSample>& contact,
                                      double contactForce, bool partial) {
    if (half.size() != contact.size() && !partial)
        throw engine::ParameterError("grain: the components have " + std::to_string(half.size()) +
                                     " and " + std::to_string(contact.size()) + " samples");
    std::vector<GrainSample> out;
    for (std::size_t k = 0; k < std::min(half.size(), contact.size()); ++k) {
        if (std::abs(half[k].time - contact[k].time) > 1e-9 * std::max(1.0, half[k].time)) {
            if (partial) break;
            throw engine::ParameterError("grain: sample " + std::to_string(k) +
                                         " is at different times in the two components");
        }
        GrainSample g;
        g.time = half[k].time;
        g.halfGrain = half[k].convergence;
        g.contact = contact[k].convergence;
        // Two contacts and the two halves of the core lie between the platens (paper 4.3).
        g.grain = 2.0 * (g.halfGrain + g.contact);
        g.platenForceError =
            std::max(std::abs(half[k].platenForce - halfForce) / halfForce,
                     std::abs(contact[k].platenForce - contactForce) / contactForce);
        g.failures = half[k].failures + contact[k].failures;
        g.contactPoints = contact[k].platenContacts;
        out.push_back(g);
    }
    return out;
}

namespace {

/// Runs f(half) and f(contact), at once when the test asks for it (independent models: one
/// core each; results do not depend on the thread count).
template <class F>
void forBoth(const GrainTestSpec& spec, ScenarioSpec& half, ScenarioSpec& contact, F f) {
    if (!spec.concurrent) {
        f(half);
        f(contact);
        return;
    }
    if (half.threads == 0) half.threads = 1;
    if (contact.threads == 0) contact.threads = 1;
    std::exception_ptr error;
    std::thread worker([&] {
        try {
            f(half);
        } catch (...) {
            error = std::current_exception();
        }
    });
    try {
        f(contact);
    } catch (...) {
        worker.join();
        throw;
    }
    worker.join();
    if (error) std::rethrow_exception(error);
}

GrainTestResult composeFromOutputs(const GrainTestSpec& spec,
                                   std::chrono::steady_clock::time_point t0) {
    GrainTestResult result;
    result.halfGrain = readRunOutputs(spec.halfGrain.output.dir);
    result.contact = readRunOutputs(spec.contact.output.dir);
    result.samples =
        composeGrain(result.halfGrain.clock.samples, spec.halfGrain.platen.force,
                     result.contact.clock.samples, spec.contact.platen.force,
                     !(result.halfGrain.clock.completed && result.contact.clock.completed));
    result.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace

GrainTestResult runGrainTest(const GrainTestSpec& spec, const RunHooks& hooks) {
    const auto t0 = std::chrono::steady_clock::now();
    fs::create_directories(spec.outDir);
    writeAtomically(spec.outDir / "test.toml", spec.text);
    writeAtomically(spec.outDir / "test_origin.txt", fs::absolute(spec.file).string() + "\n");
    ScenarioSpec half = spec.halfGrain, contact = spec.contact;
    forBoth(spec, half, contact, [&](const ScenarioSpec& s) { runComponent(s, hooks); });
    return composeFromOutputs(spec, t0);
}

GrainTestResult resumeGrainTest(const fs::path& dir, GrainTestSpec& spec, const RunHooks& hooks) {
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path testFile = dir / "test.toml", origin = dir / "test_origin.txt";
    if (!fs::exists(testFile) || !fs::exists(origin))
        throw ScenarioError(testFile.string() + ": no grain test outputs here");
    std::string originPath = readText(origin);
    while (!originPath.empty() && (originPath.back() == '\n' || originPath.back() == '\r'))
        originPath.pop_back();
    // Components are named relative to the original test file; its kept text is what ran.
    spec = parseGrainTestText(readText(testFile), originPath);
    spec.outDir = dir;
    spec.halfGrain.output.dir = dir / "halfgrain";
    spec.contact.output.dir = dir / "contact";
    ScenarioSpec half = spec.halfGrain, contact = spec.contact;
    forBoth(spec, half, contact, [&](const ScenarioSpec& s) {
        const fs::path cdir = s.output.dir;
        if (fs::exists(checkpointPath(cdir))) {
            RunHooks h = hooks;
            h.observerFor = [](const ScenarioSpec& r) { return snapshotObserver(r); };
            // The checkpoint holds the component file's text: give it the test's settings back.
            h.adjustSpec = [&s](ScenarioSpec& r) {
                r.clock.endTime = s.clock.endTime;
                r.clock.kind = s.clock.kind;
                r.clock.outputTimes = s.clock.outputTimes;
                r.output = s.output;
                r.threads = s.threads;
            };
            ResumedRun rr = resumeScene(cdir, h);
            writeRunOutputs(rr.spec, rr.run, cdir);
            if (rr.run.clock.completed) removeCheckpoint(cdir);
            return;
        }
        if (fs::exists(cdir / "summary.json") &&
            readJson(cdir / "summary.json").value("completed", false))
            return;  // finished before the interruption
        runComponent(s, hooks);
    });
    return composeFromOutputs(spec, t0);
}

void writeGrainTestOutputs(const GrainTestSpec& spec, const GrainTestResult& result) {
    const fs::path& dir = spec.outDir;
    fs::create_directories(dir);
    std::ostringstream conv;
    conv << "# agedem grain convergence: grain = 2 x (half-grain + one contact), nm, since the "
            "t = 0 equilibrium\n";
    conv << "time_s,grain_nm,halfgrain_nm,contact_nm,platen_force_error,failures,contact_points\n";
    for (const GrainSample& s : result.samples)
        conv << formatNumber(s.time) << "," << formatNumber(s.grain * 1e9) << ","
             << formatNumber(s.halfGrain * 1e9) << "," << formatNumber(s.contact * 1e9) << ","
             << formatNumber(s.platenForceError) << "," << s.failures << "," << s.contactPoints
             << "\n";
    writeAtomically(dir / "convergence.csv", conv.str());

    // The measured points in the shape of the paper's table (for the picture).
    std::ostringstream meas;
    meas << "test,rms_nm,force_N,convergence_1d_nm,convergence_5d_nm,convergence_20d_nm,role\n";
    if (!spec.test.empty()) {
        auto at = [&](double days) {
            for (const MeasuredPoint& m : spec.measured)
                if (std::abs(m.time - days * kDay) < 1e-6 * kDay)
                    return formatNumber(m.convergence * 1e9);
            return std::string();
        };
        meas << spec.test << ","
             << (spec.contact.surface ? formatNumber(spec.contact.surface->rms * 1e9) : "") << ","
             << formatNumber(spec.contact.platen.force) << "," << at(1) << "," << at(5) << ","
             << at(20) << "," << (spec.measured.empty() ? "prediction" : "calibration") << "\n";
    }
    writeAtomically(dir / "measured.csv", meas.str());

    nlohmann::json j;
    j["test"] = spec.name;
    j["test_letter"] = spec.test;
    j["test_file"] = spec.file.string();
    j["version"] = kVersion;
    j["composition"] = "grain = 2 x (halfgrain + contact)";
    std::vector<corrosion::ConvergenceSample> grain, half, contact;
    for (const GrainSample& s : result.samples) {
        grain.push_back({s.time, s.grain, 0.0, 0, 0, 0});
        half.push_back({s.time, s.halfGrain, 0.0, 0, 0, 0});
        contact.push_back({s.time, s.contact, 0.0, 0, 0, 0});
    }
    j["convergence_nm_at_days"] = {{"grain", convergenceAtDays(grain)},
                                   {"halfgrain", convergenceAtDays(half)},
                                   {"contact", convergenceAtDays(contact)}};
    if (!result.samples.empty())
        j["contact_points"] = {{"start", result.samples.front().contactPoints},
                               {"end", result.samples.back().contactPoints}};
    j["final_grain_convergence_nm"] =
        result.samples.empty() ? 0.0 : result.samples.back().grain * 1e9;
    nlohmann::json measured = nlohmann::json::object();
    for (const MeasuredPoint& m : spec.measured)
        measured[formatNumber(m.time / kDay)] = m.convergence * 1e9;
    j["measured_nm_at_days"] = measured;
    nlohmann::json comps;
    bool completed = true;
    for (const auto& [key, sp] :
         {std::pair<const char*, const ScenarioSpec*>{"halfgrain", &spec.halfGrain},
          {"contact", &spec.contact}}) {
        const nlohmann::json c = readJson(sp->output.dir / "summary.json");
        nlohmann::json e;
        e["scenario_file"] = sp->file.string();
        e["seed"] = c.value("seed", 0);
        e["particles"] = c.value("particles", 0);
        e["bonds"] = c.value("bonds", 0);
        e["failures_by_cause"] = c.value("failures_by_cause", nlohmann::json::object());
        e["failures_total"] = c.value("failures_total", 0);
        e["relaxations"] = c.value("relaxations", 0);
        e["relaxations_by_cause"] = c.value("relaxations_by_cause", nlohmann::json::object());
        e["relax_cycles"] = c.value("relax_cycles", 0);
        e["clock_wall_s"] = c.value("clock_wall_s", 0.0);
        e["packing_s"] = c.value("packing_s", 0.0);
        e["completed"] = c.value("completed", false);
        e["settings"] = c.value("settings", nlohmann::json::object());
        e["contact_points"] = c.value("contact_points", nlohmann::json::object());
        e["load_application_travel_m"] = c.value("load_application_travel_m", nlohmann::json());
        completed = completed && c.value("completed", false);
        comps[key] = e;
    }
    j["components"] = comps;
    j["completed"] = completed;
    j["wall_s"] = result.wallSeconds;
    writeAtomically(dir / "summary.json", j.dump(2) + "\n");
}

RunResult readRunOutputs(const fs::path& dir) {
    RunResult r;
    r.clock.samples = readConvergenceCsv(dir / "convergence.csv");
    const nlohmann::json s = readJson(dir / "summary.json");
    r.clock.completed = s.value("completed", false);
    r.clock.message = s.value("message", std::string());
    r.build.particles = s.value("particles", std::size_t{0});
    r.build.bonds = s.value("bonds", std::size_t{0});
    r.clock.relaxations = s.value("relaxations", std::size_t{0});
    r.clock.relaxCycles = s.value("relax_cycles", 0L);
    r.clock.loadApplicationFailures = s.value("failures_load_application", std::size_t{0});
    r.stateHash = std::stoull(s.value("state_hash", std::string("0")), nullptr, 16);
    r.failures = readFailuresCsv(dir / "failures.csv");
    return r;
}

}  // namespace agedem::scene
