// Kept runs of a calibration (KeptRuns.hpp; docs/calibration.md, "Kept runs").
#include "Hash.hpp"
#include "Log.hpp"
#include "RunErrors.hpp"

#include <agedem/scene/KeptRuns.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace agedem::scene {

namespace fs = std::filesystem;

namespace {

using detail::fnv1a;

const char* sourceName(KeptRun::Source s) {
    switch (s) {
        case KeptRun::Source::Kept:
            return "kept";
        case KeptRun::Source::Resumed:
            return "resumed";
        case KeptRun::Source::AtCheckpoint:
            return "read at its checkpoint";
        case KeptRun::Source::Run:
            break;
    }
    return "run";
}

nlohmann::json recordJson(const std::string& identity, const KeptRun& run) {
    nlohmann::json samples = nlohmann::json::array();
    for (const corrosion::ConvergenceSample& s : run.samples) {
        nlohmann::json row = {s.time,     s.convergence, s.platenForce,
                              s.failures, s.activeBonds, s.platenContacts};
        for (const std::size_t n : s.failuresByCause) row.push_back(n);
        samples.push_back(std::move(row));
    }
    return {{"format", kKeptRunFormat}, {"identity", identity},   {"completed", run.completed},
            {"paused", run.paused},     {"message", run.message}, {"wall_s", run.wallSeconds},
            {"samples", samples}};
}

std::pair<std::string, KeptRun> recordOf(const nlohmann::json& j) {
    if (j.at("format").get<int>() != kKeptRunFormat)
        throw std::invalid_argument("kept run: format " + j.at("format").dump() +
                                    " (this agedem writes " + std::to_string(kKeptRunFormat) + ")");
    KeptRun run;
    run.completed = j.at("completed").get<bool>();
    // Absent in the records kept before pauses existed (none of them paused).
    run.paused = j.value("paused", false);
    run.message = j.at("message").get<std::string>();
    run.wallSeconds = j.at("wall_s").get<double>();
    for (const auto& s : j.at("samples")) {
        corrosion::ConvergenceSample c;
        c.time = s.at(0).get<double>();
        c.convergence = s.at(1).get<double>();
        c.platenForce = s.at(2).get<double>();
        c.failures = s.at(3).get<std::size_t>();
        c.activeBonds = s.at(4).get<std::size_t>();
        c.platenContacts = s.at(5).get<std::size_t>();
        for (std::size_t k = 0; k < c.failuresByCause.size(); ++k)
            c.failuresByCause[k] = s.at(6 + k).get<std::size_t>();
        run.samples.push_back(c);
    }
    run.source = KeptRun::Source::Kept;
    return {j.at("identity").get<std::string>(), std::move(run)};
}

}  // namespace

std::string encodeKeptRun(const std::string& identity, const KeptRun& run) {
    return recordJson(identity, run).dump();
}

std::pair<std::string, KeptRun> decodeKeptRun(const std::string& record) {
    try {
        return recordOf(nlohmann::json::parse(record));
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("kept run record: ") + e.what());
    }
}

KeptRuns::KeptRuns(fs::path dir, double checkpointInterval)
    : m_dir(std::move(dir)), m_checkpointInterval(checkpointInterval) {}

fs::path KeptRuns::runDir(const std::string& identity) const {
    char name[17];
    std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(fnv1a(identity)));
    return m_dir / name;
}

std::optional<KeptRun> KeptRuns::find(const std::string& identity) const {
    if (!enabled()) return std::nullopt;
    std::ifstream in(runDir(identity) / "run.json");
    if (!in) return std::nullopt;
    std::ostringstream os;
    os << in.rdbuf();
    try {
        auto [kept, run] = decodeKeptRun(os.str());
        // Another identity under the same hash, or an older format: run it again (the new
        // record replaces the old one).
        if (kept != identity) return std::nullopt;
        return run;
    } catch (const std::invalid_argument& e) {
        logger()->warn("kept run {}: {}; running it again", runDir(identity).string(), e.what());
        return std::nullopt;
    }
}

KeptRunStatus KeptRuns::status(const std::string& identity) const {
    KeptRunStatus st;
    if (std::optional<KeptRun> kept = find(identity)) {
        st.state = kept->completed ? KeptRunStatus::State::Completed : KeptRunStatus::State::Failed;
        st.kept = std::move(kept);
        return st;
    }
    if (!enabled() || !fs::exists(checkpointPath(runDir(identity)))) return st;
    try {
        st.checkpoint = readCheckpointStatus(runDir(identity));
        st.state = KeptRunStatus::State::InProgress;
    } catch (const ScenarioError& e) {
        st.note = e.what();
    }
    return st;
}

void KeptRuns::keep(const std::string& identity, const KeptRun& run) const {
    if (!enabled() || run.paused) return;
    const fs::path dir = runDir(identity);
    fs::create_directories(dir);
    writeAtomically(dir / "run.json", encodeKeptRun(identity, run) + "\n");
    removeCheckpoint(dir);
}

KeptRun KeptRuns::run(const ScenarioSpec& spec, const std::string& identity, const RunHooks& hooks,
                      const std::function<void(const RunResult&)>& ran) const {
    if (std::optional<KeptRun> kept = find(identity)) return *kept;
    const auto t0 = std::chrono::steady_clock::now();
    KeptRun out;
    const bool pausing = hooks.pauseAfterSample > 0.0;
    if (pausing && enabled()) {
        // Far enough already: its checkpoint's samples are what a run to the pause would give.
        const KeptRunStatus st = status(identity);
        if (st.state == KeptRunStatus::State::InProgress && !st.checkpoint->samples.empty() &&
            st.checkpoint->samples.back().time >= hooks.pauseAfterSample) {
            out.paused = true;
            out.source = KeptRun::Source::AtCheckpoint;
            out.samples = st.checkpoint->samples;
            out.wallSeconds = st.checkpoint->wallSeconds;
            out.message = "read at its checkpoint, which has a sample at " +
                          formatNumber(out.samples.back().time) + " s" +
                          ", past the pause asked for";
            return out;
        }
    }
    double clockWall = 0.0;  // s: the clock's own count, its time before a resumption included
    try {
        RunResult result;
        if (!enabled()) {
            result = runScene(spec);
        } else {
            ScenarioSpec s = spec;
            s.output.dir = runDir(identity);
            // A pause needs its checkpoint even where no interval was asked for: only the
            // pause writes one then.
            s.output.checkpointInterval =
                m_checkpointInterval > 0.0
                    ? m_checkpointInterval
                    : (pausing ? std::numeric_limits<double>::infinity() : 0.0);
            bool resumed = false;
            result = runOrResumeScene(s, hooks, resumed);
            if (resumed) out.source = KeptRun::Source::Resumed;
        }
        if (ran) ran(result);
        clockWall = result.clock.wallSeconds;
        out.completed = result.clock.completed;
        out.paused = result.clock.paused;
        out.message = result.clock.message;
        out.samples = std::move(result.clock.samples);
    } catch (const std::exception& e) {
        // The run's own errors are kept as a run that did not complete, with the reason;
        // anything else propagates and keeps nothing.
        if (!detail::recursOnRerun(e)) throw;
        out.completed = false;
        out.message = e.what();
        out.samples.clear();
    }
    out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // A resumed run: what the whole run took (its build, done before the checkpoint, aside).
    if (out.source == KeptRun::Source::Resumed) out.wallSeconds = clockWall;
    if (out.paused) {
        logger()->debug("paused run {} at its checkpoint after {:.1f} s", runDir(identity).string(),
                        out.wallSeconds);
        return out;
    }
    keep(identity, out);
    logger()->debug("kept run {}: {} in {:.1f} s", runDir(identity).string(),
                    sourceName(out.source), out.wallSeconds);
    return out;
}

}  // namespace agedem::scene
