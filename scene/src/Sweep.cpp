// `agedem sweep` (Sweep.hpp; docs/calibration.md, "Sweeps"): parse and validate every variant
// first (nothing is written for a bad sweep file), then run variants as independent scenes.
#include "CartesianProduct.hpp"
#include "InputFile.hpp"
#include "SummaryJson.hpp"

#include <agedem/scene/Output.hpp>
#include <agedem/scene/Sweep.hpp>

#include <spdlog/fmt/fmt.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

namespace agedem::scene {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kSweepSchemaVersion = 1;

bool safeName(const std::string& s) {
    if (s.empty() || s == "." || s == "..") return false;
    return std::all_of(s.begin(), s.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '.' || c == '_' || c == '-';
    });
}

std::vector<Override> overridesOf(const toml::table& set, const fs::path& file,
                                  const std::string& where) {
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    detail::flatten(set, "", leaves);
    std::vector<Override> out;
    for (const auto& [key, node] : leaves) {
        if (key == "output.dir")
            throw ScenarioError(file.string() + ": " + where + "." + key +
                                ": the sweep owns the output directories (use `out`)");
        out.push_back({key, detail::overrideValue(*node, file, where + "." + key)});
    }
    return out;
}

/// The [grid] table: every combination of the listed values, the last key varying fastest
/// (keys in the sorted order toml++ iterates them).
std::vector<std::vector<Override>> gridOf(const toml::table& grid, const fs::path& file) {
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    detail::flatten(grid, "", leaves);
    std::vector<std::pair<std::string, std::vector<OverrideValue>>> axes;
    for (const auto& [key, node] : leaves) {
        const toml::array* a = node->as_array();
        if (!a || a->empty())
            throw ScenarioError(file.string() + ": grid." + key +
                                ": must be a non-empty array of values");
        if (key == "output.dir")
            throw ScenarioError(file.string() + ": grid." + key +
                                ": the sweep owns the output directories (use `out`)");
        std::vector<OverrideValue> values;
        for (const auto& e : *a) values.push_back(detail::overrideValue(e, file, "grid." + key));
        axes.emplace_back(key, std::move(values));
    }
    std::vector<std::size_t> sizes;
    for (const auto& axis : axes) sizes.push_back(axis.second.size());
    std::vector<std::vector<Override>> out;
    for (const auto& at : detail::cartesianProduct(sizes)) {
        std::vector<Override> v;
        for (std::size_t k = 0; k < axes.size(); ++k)
            v.push_back({axes[k].first, axes[k].second[at[k]]});
        out.push_back(std::move(v));
    }
    return out;
}

}  // namespace

SweepSpec parseSweepText(const std::string& text, const fs::path& file) {
    const toml::table root = detail::parseToml(text, file);
    detail::Keys top(root, "", file);
    const std::int64_t version = top.integer("schema_version", -1, -1, 1000);
    if (version == -1) top.fail("schema_version", "missing (this agedem reads schema_version = 1)");
    if (version != kSweepSchemaVersion)
        top.fail("schema_version",
                 "unsupported version " + std::to_string(version) + " (this agedem reads 1)");
    SweepSpec s;
    s.file = file;
    const auto scene = top.text("scene");
    if (!scene) top.fail("scene", "missing (the base scene file, relative to this file)");
    const fs::path scenePath = detail::besideFile(file, *scene);
    s.base = readSceneSource(scenePath);
    s.outDir = top.text("out", "out/" + file.stem().string());
    s.concurrent = static_cast<int>(top.integer("concurrent", 0, 0, 4096));
    s.threadsPerRun = static_cast<int>(top.integer("threads_per_run", 0, 0, 256));
    s.checkpointInterval = top.number("checkpoint_interval", 0.0);
    if (!(s.checkpointInterval >= 0.0 && s.checkpointInterval <= 86400.0 * 365.0))
        top.fail("checkpoint_interval", "must be >= 0 s of wall time (0: the scene's setting)");
    top.text("description", "");

    std::set<std::string> names;
    auto addVariant = [&](SweepVariant v, const std::string& key) {
        if (!safeName(v.name))
            top.fail(key, "name \"" + v.name +
                              "\" must be letters, digits, '.', '_' or '-' (it names a directory)");
        if (!names.insert(v.name).second) top.fail(key, "duplicate name \"" + v.name + "\"");
        s.variants.push_back(std::move(v));
    };
    if (const toml::array* variants = top.array("variant")) {
        for (std::size_t k = 0; k < variants->size(); ++k) {
            const std::string key = "variant[" + std::to_string(k) + "]";
            const toml::table* t = (*variants)[k].as_table();
            if (!t) top.fail(key, "must be a table ([[variant]])");
            detail::Keys r(*t, key, file);
            SweepVariant v;
            const auto name = r.text("name");
            if (!name) r.fail("name", "missing");
            v.name = *name;
            if (const toml::table* set = r.table("set"))
                v.set = overridesOf(*set, file, key + ".set");
            r.rejectUnknown();
            addVariant(std::move(v), key);
        }
    }
    if (const toml::table* grid = top.table("grid")) {
        const auto combos = gridOf(*grid, file);
        if (combos.empty()) top.fail("grid", "must list at least one key with values");
        for (std::size_t k = 0; k < combos.size(); ++k)
            addVariant({fmt::format("grid-{:03d}", k), combos[k]}, "grid");
    }
    top.rejectUnknown();
    if (s.variants.empty()) top.fail("variant", "no variants: add [[variant]] tables or a [grid]");

    // Every variant through the scenario parser now, so that a bad override is reported before
    // any run starts or any file is written.
    for (const SweepVariant& v : s.variants) {
        const std::string context = file.string() + ": variant " + v.name;
        ScenarioSpec spec = sceneWithOverrides(s.base, v.set, context);
        s.identities.push_back(std::string("agedem ") + kVersion + ", sweep variant\n" +
                               applyOverrides(s.base, v.set, context));
        spec.name = spec.name + "/" + v.name;
        s.scenes.push_back(std::move(spec));
    }
    setSweepOutDir(s, s.outDir);
    return s;
}

void setSweepOutDir(SweepSpec& sweep, const fs::path& dir) {
    sweep.outDir = dir;
    for (std::size_t k = 0; k < sweep.scenes.size(); ++k)
        sweep.scenes[k].output.dir = dir / sweep.variants[k].name;
}

SweepSpec parseSweepFile(const fs::path& file) {
    return parseSweepText(detail::fileText(file, "sweep file"), file);
}

namespace {

/// The row kept in a variant's row.json when it holds this identity.
std::optional<SweepRow> keptRow(const fs::path& file, const std::string& identity) {
    std::ifstream in(file);
    if (!in) return std::nullopt;
    std::ostringstream os;
    os << in.rdbuf();
    try {
        const nlohmann::json j = nlohmann::json::parse(os.str());
        if (j.at("identity").get<std::string>() != identity) return std::nullopt;
        SweepRow row = decodeRow(j.at("row").get<std::string>());
        row.kept = true;
        return row;
    } catch (const std::exception&) {
        return std::nullopt;  // cut short or of another agedem: run the variant again
    }
}

}  // namespace

SweepRow runSweepVariant(const SweepSpec& sweep, std::size_t index, int threads,
                         const RunHooks& hooks) {
    ScenarioSpec spec = sweep.scenes.at(index);
    if (threads > 0) spec.threads = threads;  // results do not depend on it (ARCHITECTURE.md)
    if (sweep.checkpointInterval > 0.0) spec.output.checkpointInterval = sweep.checkpointInterval;
    const std::string& identity = sweep.identities.at(index);
    const fs::path rowFile = spec.output.dir / "row.json";
    if (std::optional<SweepRow> kept = keptRow(rowFile, identity)) {
        kept->index = index;
        return *kept;
    }
    SweepRow row;
    row.index = index;
    row.name = sweep.variants[index].name;
    row.overrides = describe(sweep.variants[index].set);
    const auto t0 = std::chrono::steady_clock::now();
    bool keep = true;
    try {
        bool resumed = false;
        const RunResult run = runOrResumeScene(spec, hooks, resumed);
        writeRunOutputs(spec, run, spec.output.dir);
        removeCheckpoint(spec.output.dir);
        row.completed = run.clock.completed;
        row.message = run.clock.message;
        if (!run.clock.samples.empty()) {
            row.finalTime = run.clock.samples.back().time;
            row.finalConvergence = run.clock.samples.back().convergence;
        }
        row.failures = run.failures.size();
        row.loadApplicationFailures = run.clock.loadApplicationFailures;
        row.relaxations = run.clock.relaxations;
        row.relaxCycles = run.clock.relaxCycles;
        row.particles = run.build.particles;
        row.bonds = run.build.bonds;
        row.stateHash = run.stateHash;
    } catch (const std::exception& e) {
        row.completed = false;
        row.message = e.what();
        // The run's own errors would recur; anything else (a full disk, an interruption) is
        // not the variant's result.
        keep = dynamic_cast<const std::invalid_argument*>(&e) != nullptr ||
               dynamic_cast<const ScenarioError*>(&e) != nullptr;
    }
    row.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (keep) {
        try {
            fs::create_directories(spec.output.dir);
            writeAtomically(
                rowFile,
                nlohmann::json{{"identity", identity}, {"row", encodeRow(row)}}.dump() + "\n");
        } catch (const std::exception& e) {
            row.completed = false;
            row.message = "cannot keep its row: " + std::string(e.what());
        }
    }
    return row;
}

std::vector<SweepRow> runSweepVariants(const SweepSpec& sweep,
                                       const std::vector<std::size_t>& indices, int concurrent,
                                       int threadsPerRun) {
    std::vector<SweepRow> rows(indices.size());
    const std::size_t workers =
        std::min<std::size_t>(indices.size(), static_cast<std::size_t>(std::max(concurrent, 1)));
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t k = next++; k < indices.size(); k = next++)
            rows[k] = runSweepVariant(sweep, indices[k], threadsPerRun);
    };
    if (workers <= 1) {
        work();
        return rows;
    }
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(work);
    for (std::thread& t : pool) t.join();
    return rows;
}

std::vector<std::size_t> variantsOfRank(std::size_t variants, int rank, int ranks) {
    std::vector<std::size_t> out;
    for (std::size_t k = static_cast<std::size_t>(rank); k < variants;
         k += static_cast<std::size_t>(std::max(ranks, 1)))
        out.push_back(k);
    return out;
}

std::string sweepTable(std::vector<SweepRow> rows) {
    std::sort(rows.begin(), rows.end(),
              [](const SweepRow& a, const SweepRow& b) { return a.index < b.index; });
    std::ostringstream os;
    os << "name,overrides,completed,final_time_s,final_convergence_m,failures,"
          "load_application_failures,relaxations,relax_cycles,particles,bonds,state_hash,"
          "message,wall_s\n";
    for (const SweepRow& r : rows)
        os << csvCell(r.name) << "," << csvCell(r.overrides) << "," << (r.completed ? 1 : 0) << ","
           << formatNumber(r.finalTime) << "," << formatNumber(r.finalConvergence) << ","
           << r.failures << "," << r.loadApplicationFailures << "," << r.relaxations << ","
           << r.relaxCycles << "," << r.particles << "," << r.bonds << ","
           << fmt::format("{:016x}", r.stateHash) << "," << csvCell(r.message) << ","
           << formatNumber(r.wallSeconds) << "\n";
    return os.str();
}

std::string encodeRow(const SweepRow& r) {
    nlohmann::json j;
    j["index"] = r.index;
    j["name"] = r.name;
    j["overrides"] = r.overrides;
    j["completed"] = r.completed;
    j["message"] = r.message;
    j["final_time"] = r.finalTime;
    j["final_convergence"] = r.finalConvergence;
    j["failures"] = r.failures;
    j["load_failures"] = r.loadApplicationFailures;
    j["relaxations"] = r.relaxations;
    j["relax_cycles"] = r.relaxCycles;
    j["particles"] = r.particles;
    j["bonds"] = r.bonds;
    j["state_hash"] = r.stateHash;
    j["wall"] = r.wallSeconds;
    j["kept"] = r.kept;
    return j.dump();
}

SweepRow decodeRow(const std::string& record) {
    try {
        const nlohmann::json j = nlohmann::json::parse(record);
        SweepRow r;
        r.index = j.at("index").get<std::size_t>();
        r.name = j.at("name").get<std::string>();
        r.overrides = j.at("overrides").get<std::string>();
        r.completed = j.at("completed").get<bool>();
        r.message = j.at("message").get<std::string>();
        r.finalTime = j.at("final_time").get<double>();
        r.finalConvergence = j.at("final_convergence").get<double>();
        r.failures = j.at("failures").get<std::size_t>();
        r.loadApplicationFailures = j.at("load_failures").get<std::size_t>();
        r.relaxations = j.at("relaxations").get<std::size_t>();
        r.relaxCycles = j.at("relax_cycles").get<long>();
        r.particles = j.at("particles").get<std::size_t>();
        r.bonds = j.at("bonds").get<std::size_t>();
        r.stateHash = j.at("state_hash").get<std::uint64_t>();
        r.wallSeconds = j.at("wall").get<double>();
        r.kept = j.value("kept", false);
        return r;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("sweep row record: ") + e.what());
    }
}

}  // namespace agedem::scene
