// `agedem sweep` (Sweep.hpp; docs/calibration.md, "Sweeps"): parse and validate every variant
// first (nothing is written for a bad sweep file), then run variants as independent scenes.
#include "CartesianProduct.hpp"
#include "InputFile.hpp"
#include "RunErrors.hpp"
#include "SummaryJson.hpp"

#include <agedem/scene/Output.hpp>
#include <agedem/scene/Sweep.hpp>

#include <spdlog/fmt/fmt.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <limits>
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
            v.reference = r.text("reference", "");
            r.rejectUnknown();
            addVariant(std::move(v), key);
        }
    }
    if (const toml::table* grid = top.table("grid")) {
        const auto combos = gridOf(*grid, file);
        if (combos.empty()) top.fail("grid", "must list at least one key with values");
        for (std::size_t k = 0; k < combos.size(); ++k)
            addVariant({fmt::format("grid-{:03d}", k), combos[k], ""}, "grid");
    }
    top.rejectUnknown();
    if (s.variants.empty()) top.fail("variant", "no variants: add [[variant]] tables or a [grid]");
    for (std::size_t k = 0; k < s.variants.size(); ++k) {
        const std::string& ref = s.variants[k].reference;
        if (ref.empty()) continue;
        const std::string key = "variant[" + std::to_string(k) + "].reference";
        if (ref == s.variants[k].name) top.fail(key, "\"" + ref + "\" is the variant itself");
        if (!names.count(ref)) top.fail(key, "no variant is named \"" + ref + "\"");
    }

    if (isGrainTestFile(scenePath)) {
        // A checkpoint interval goes into each variant's test text, which a resumed test
        // re-reads (resumeGrainTest).
        for (SweepVariant& v : s.variants)
            if (s.checkpointInterval > 0.0)
                v.set.push_back({"output.checkpoint_interval", s.checkpointInterval});
        for (const SweepVariant& v : s.variants) {
            const std::string context = file.string() + ": variant " + v.name;
            const std::string variantText = applyOverrides(s.base, v.set, context);
            GrainTestSpec t;
            try {
                t = parseGrainTestText(variantText, scenePath);
            } catch (const ScenarioError& e) {
                throw ScenarioError(context + ": " + e.what());
            }
            t.name = t.name + "/" + v.name;
            s.identities.push_back(std::string("agedem ") + kVersion +
                                   ", grain-test sweep variant\n" + variantText +
                                   "\n# halfgrain\n" + readSceneSource(t.halfGrainFile).text +
                                   "\n# contact\n" + readSceneSource(t.contactFile).text);
            s.tests.push_back(std::move(t));
        }
        s.times = s.tests.front().settings.times.value_or(std::vector<double>{});
        setSweepOutDir(s, s.outDir);
        return s;
    }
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
    s.times = s.scenes.front().output.times;
    setSweepOutDir(s, s.outDir);
    return s;
}

void setSweepOutDir(SweepSpec& sweep, const fs::path& dir) {
    sweep.outDir = dir;
    for (std::size_t k = 0; k < sweep.scenes.size(); ++k)
        sweep.scenes[k].output.dir = dir / sweep.variants[k].name;
    for (std::size_t k = 0; k < sweep.tests.size(); ++k) {
        GrainTestSpec& t = sweep.tests[k];
        t.outDir = dir / sweep.variants[k].name;
        t.halfGrain.output.dir = t.outDir / "halfgrain";
        t.contact.output.dir = t.outDir / "contact";
    }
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

/// The convergence at each of `times` from samples at exact times (NaN where there is none).
template <class Sample, class Value>
std::vector<double> valuesAt(const std::vector<double>& times, const std::vector<Sample>& samples,
                             Value value) {
    std::vector<double> out;
    for (double t : times) {
        double v = std::numeric_limits<double>::quiet_NaN();
        for (const Sample& smp : samples)
            if (smp.time == t) v = value(smp);
        out.push_back(v);
    }
    return out;
}

/// A scene variant: run (or resume) it, write its outputs, fill the row.
void runSceneVariant(const SweepSpec& sweep, ScenarioSpec spec, const RunHooks& hooks,
                     SweepRow& row) {
    if (sweep.checkpointInterval > 0.0) spec.output.checkpointInterval = sweep.checkpointInterval;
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
    row.atTimes = valuesAt(sweep.times, run.clock.samples,
                           [](const corrosion::ConvergenceSample& c) { return c.convergence; });
    for (const corrosion::ConvergenceSample& c : run.clock.samples)
        row.samples.emplace_back(c.time, c.convergence);
}

/// A grain-test variant: run both components (or resume the test from its outputs), write the
/// test's outputs, fill the row with the grain convergence and both components' counts.
void runGrainVariant(const SweepSpec& sweep, std::size_t index, int threads, const RunHooks& hooks,
                     SweepRow& row) {
    GrainTestSpec test = sweep.tests.at(index);
    if (threads > 0) test.halfGrain.threads = test.contact.threads = threads;
    const fs::path kept = test.outDir / "test.toml";
    GrainTestResult r;
    std::ifstream in(kept);
    std::ostringstream text;
    text << in.rdbuf();
    // The same test started before (its text is this variant's): resume it, keeping a finished
    // component and continuing a checkpointed one.
    if (in && text.str() == test.text)
        r = resumeGrainTest(test.outDir, test, hooks);
    else
        r = runGrainTest(test, hooks);
    writeGrainTestOutputs(test, r);
    for (const fs::path& d : {test.halfGrain.output.dir, test.contact.output.dir})
        removeCheckpoint(d);
    const RunResult& h = r.halfGrain;
    const RunResult& c = r.contact;
    row.completed = h.clock.completed && c.clock.completed;
    row.message = "half-grain: " + h.clock.message + "; contact: " + c.clock.message;
    if (!r.samples.empty()) {
        row.finalTime = r.samples.back().time;
        row.finalConvergence = r.samples.back().grain;
    }
    row.failures = h.failures.size() + c.failures.size();
    row.loadApplicationFailures = h.clock.loadApplicationFailures + c.clock.loadApplicationFailures;
    row.relaxations = h.clock.relaxations + c.clock.relaxations;
    row.relaxCycles = h.clock.relaxCycles + c.clock.relaxCycles;
    row.particles = h.build.particles + c.build.particles;
    row.bonds = h.build.bonds + c.build.bonds;
    // One hash for the pair, order-sensitive.
    row.stateHash = h.stateHash ^ (c.stateHash * 0x9e3779b97f4a7c15ull + 0x7f4a7c15ull);
    row.atTimes = valuesAt(sweep.times, r.samples, [](const GrainSample& g) { return g.grain; });
    for (const GrainSample& g : r.samples) row.samples.emplace_back(g.time, g.grain);
}

}  // namespace

SweepRow runSweepVariant(const SweepSpec& sweep, std::size_t index, int threads,
                         const RunHooks& hooks) {
    const std::string& identity = sweep.identities.at(index);
    const fs::path dir =
        sweep.onGrainTests() ? sweep.tests.at(index).outDir : sweep.scenes.at(index).output.dir;
    const fs::path rowFile = dir / "row.json";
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
        if (sweep.onGrainTests()) {
            runGrainVariant(sweep, index, threads, hooks, row);
        } else {
            ScenarioSpec spec = sweep.scenes.at(index);
            if (threads > 0) spec.threads = threads;  // results do not depend on it
            runSceneVariant(sweep, std::move(spec), hooks, row);
        }
    } catch (const std::exception& e) {
        row.completed = false;
        row.message = e.what();
        // The run's own errors are the variant's result; a full disk or an interruption is not.
        keep = detail::recursOnRerun(e);
    }
    row.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (keep) {
        try {
            fs::create_directories(dir);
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

namespace {

/// The difference of `run`'s curve from `ref`'s (ReferenceDifference), matched by sample time.
ReferenceDifference differenceOf(const SweepRow& run, const SweepRow& ref) {
    ReferenceDifference d;
    d.reference = ref.name;
    if (!ref.completed || ref.samples.empty()) return d;
    const auto [endTime, endValue] = ref.samples.back();
    const double scale = std::abs(endValue);
    if (!(scale > 0.0)) return d;
    std::map<double, double> at(ref.samples.begin(), ref.samples.end());
    double largest = -1.0;
    for (const auto& [time, value] : run.samples) {
        const auto it = at.find(time);
        if (time <= 0.0 || it == at.end()) continue;
        ++d.commonSamples;
        const double diff = std::abs(value - it->second) / scale;
        if (diff > largest) {
            largest = diff;
            d.largestAt = time;
        }
        if (time == endTime) d.atEnd = diff;
    }
    if (d.commonSamples > 0) d.largest = largest;
    return d;
}

}  // namespace

void measureAgainstReferences(const SweepSpec& sweep, std::vector<SweepRow>& rows) {
    std::map<std::string, const SweepRow*> byName;
    for (const SweepRow& r : rows) byName[r.name] = &r;
    // differenceOf reads the rows' samples only, so the rows can take their result in place.
    for (SweepRow& r : rows) {
        const std::string& ref = sweep.variants.at(r.index).reference;
        r.againstReference = ReferenceDifference{};
        r.againstReference.reference = ref;
        const auto it = byName.find(ref);
        if (!ref.empty() && it != byName.end()) r.againstReference = differenceOf(r, *it->second);
    }
}

std::string sweepTable(std::vector<SweepRow> rows, const std::vector<double>& times) {
    std::sort(rows.begin(), rows.end(),
              [](const SweepRow& a, const SweepRow& b) { return a.index < b.index; });
    const bool references = std::any_of(rows.begin(), rows.end(), [](const SweepRow& r) {
        return !r.againstReference.reference.empty();
    });
    auto cell = [](double v) { return std::isfinite(v) ? formatNumber(v) : std::string(); };
    std::ostringstream os;
    os << "name,overrides,completed,final_time_s,final_convergence_m,failures,"
          "load_application_failures,relaxations,relax_cycles,particles,bonds,state_hash,";
    for (double t : times) os << "convergence_at_" << formatNumber(t) << "s_m,";
    if (references)
        os << "reference,largest_difference,largest_difference_at_s,difference_at_end,"
              "common_samples,";
    os << "message,wall_s\n";
    for (const SweepRow& r : rows) {
        os << csvCell(r.name) << "," << csvCell(r.overrides) << "," << (r.completed ? 1 : 0) << ","
           << formatNumber(r.finalTime) << "," << formatNumber(r.finalConvergence) << ","
           << r.failures << "," << r.loadApplicationFailures << "," << r.relaxations << ","
           << r.relaxCycles << "," << r.particles << "," << r.bonds << ","
           << fmt::format("{:016x}", r.stateHash) << ",";
        for (std::size_t k = 0; k < times.size(); ++k) {
            const double v =
                k < r.atTimes.size() ? r.atTimes[k] : std::numeric_limits<double>::quiet_NaN();
            os << cell(v) << ",";
        }
        if (references) {
            const ReferenceDifference& d = r.againstReference;
            os << csvCell(d.reference) << "," << cell(d.largest) << "," << cell(d.largestAt) << ","
               << cell(d.atEnd) << ","
               << (d.reference.empty() ? "" : std::to_string(d.commonSamples)) << ",";
        }
        os << csvCell(r.message) << "," << formatNumber(r.wallSeconds) << "\n";
    }
    return os.str();
}

std::string sweepSummary(const SweepSpec& sweep, const std::vector<SweepRow>& rows) {
    auto stats = [&](auto valueOf) {
        std::vector<double> v;
        for (const SweepRow& r : rows)
            if (r.completed && std::isfinite(valueOf(r))) v.push_back(valueOf(r));
        nlohmann::json j;
        j["count"] = v.size();
        if (v.empty()) return j;
        double mean = 0.0;
        for (double x : v) mean += x / static_cast<double>(v.size());
        double ss = 0.0;
        for (double x : v) ss += (x - mean) * (x - mean);
        j["mean_m"] = mean;
        j["sd_m"] = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
        j["min_m"] = *std::min_element(v.begin(), v.end());
        j["max_m"] = *std::max_element(v.begin(), v.end());
        return j;
    };
    nlohmann::json j;
    j["sweep_file"] = sweep.file.string();
    j["variants"] = rows.size();
    j["what"] = sweep.onGrainTests() ? "grain convergence, 2 x (half-grain + contact)"
                                     : "convergence of the scene";
    j["spread"] = "sample standard deviation over the completed variants";
    nlohmann::json at = nlohmann::json::array();
    for (std::size_t k = 0; k < sweep.times.size(); ++k) {
        nlohmann::json e = stats([k](const SweepRow& r) {
            return k < r.atTimes.size() ? r.atTimes[k] : std::numeric_limits<double>::quiet_NaN();
        });
        e["time_s"] = sweep.times[k];
        at.push_back(e);
    }
    j["at_times"] = at;
    j["final"] = stats([](const SweepRow& r) { return r.finalConvergence; });
    return j.dump(2) + "\n";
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
    nlohmann::json at = nlohmann::json::array();
    for (double v : r.atTimes) at.push_back(std::isfinite(v) ? nlohmann::json(v) : nullptr);
    j["at_times"] = at;
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& [time, value] : r.samples) samples.push_back({time, value});
    j["samples"] = samples;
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
        if (j.contains("at_times"))
            for (const auto& v : j.at("at_times"))
                r.atTimes.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                : v.get<double>());
        if (j.contains("samples"))
            for (const auto& s : j.at("samples"))
                r.samples.emplace_back(s.at(0).get<double>(), s.at(1).get<double>());
        return r;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("sweep row record: ") + e.what());
    }
}

}  // namespace agedem::scene
