// Checkpoint files of long runs and their resumption (docs/checkpoints.md, "The checkpoint
// file"). The simulation and clock records come from the engine and corrosion libraries; this
// file adds the scene around them (scenario text, build report) and a checksum, and owns the
// atomic replacement of DIR/checkpoint.bin.
#include "Hash.hpp"
#include "Log.hpp"

#include <agedem/engine/BinaryIo.hpp>
#include <agedem/scene/Checkpoint.hpp>
#include <agedem/scene/ScenarioParser.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace agedem::scene {

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kMagic = 0x4b434e4d45474741ull;  // "AGGEMNCK" read little-endian
constexpr std::uint64_t kVersion = 2;

using detail::fnv1a;

void writeBuild(engine::BinaryWriter& w, const BuildReport& b) {
    w.u64(b.packedParticles);
    w.u64(b.particles);
    w.u64(b.bonds);
    w.f64(b.meanRadius);
    w.f64(b.porosity);
    w.f64(b.packingSeconds);
    w.f64(b.carvedRms);
    w.f64(b.surfaceRms);
    w.f64(b.topZ);
    w.f64(b.contactArea);
    w.f64(b.lateralArea);
}
BuildReport readBuild(engine::BinaryReader& r) {
    BuildReport b;
    b.packedParticles = r.u64();
    b.particles = r.u64();
    b.bonds = r.u64();
    b.meanRadius = r.f64();
    b.porosity = r.f64();
    b.packingSeconds = r.f64();
    b.carvedRms = r.f64();
    b.surfaceRms = r.f64();
    b.topZ = r.f64();
    b.contactArea = r.f64();
    b.lateralArea = r.f64();
    return b;
}

/// Writes bytes to path through a synced temporary sibling and a rename: the old file stays
/// until the new one is complete on disk.
void replaceAtomically(const fs::path& path, const std::string& bytes) {
    const fs::path tmp = path.string() + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(tmp.string() + ": cannot write: " + std::strerror(errno));
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int e = errno;
            ::close(fd);
            throw std::runtime_error(tmp.string() + ": write failed: " + std::strerror(e));
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0)
        throw std::runtime_error(tmp.string() + ": write failed: " + std::strerror(errno));
    fs::rename(tmp, path);
}

std::string readText(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ScenarioError(file.string() + ": cannot read the scenario file for checkpoints");
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

/// Everything a checkpoint holds besides the two library records.
struct Header {
    std::string scenarioPath, scenarioText;
    BuildReport build;
};

/// ClockSettings with the checkpoint writer into dir and the progress hook installed.
corrosion::ClockSettings clockWithHooks(const ScenarioSpec& spec, const Header& header,
                                        const RunHooks& hooks) {
    corrosion::ClockSettings clock = spec.clock;
    clock.progress = hooks.progress;
    clock.pauseAfterSample = hooks.pauseAfterSample;
    if (hooks.observerFor) clock.sampleObserver = hooks.observerFor(spec);
    if (spec.output.checkpointInterval > 0.0) {
        const fs::path dir = spec.output.dir;
        fs::create_directories(dir);
        clock.checkpoint.wallInterval = spec.output.checkpointInterval;
        clock.checkpoint.write = [dir, header, hooks](const engine::Simulation& sim,
                                                      const corrosion::ClockResumeState& state) {
            std::ostringstream os;
            engine::BinaryWriter w(os);
            w.u64(kMagic);
            w.u64(kVersion);
            w.text(header.scenarioPath);
            w.text(header.scenarioText);
            writeBuild(w, header.build);
            sim.saveState(os);
            state.save(os);
            std::string bytes = os.str();
            std::ostringstream tail;
            engine::BinaryWriter(tail).u64(fnv1a(bytes));
            bytes += tail.str();
            const fs::path path = checkpointPath(dir);
            replaceAtomically(path, bytes);
            if (hooks.checkpointWritten) hooks.checkpointWritten(path);
        };
    }
    return clock;
}

RunResult resultOf(const BuildReport& build, const engine::Simulation& sim,
                   corrosion::ClockReport report) {
    RunResult out;
    out.build = build;
    out.clock = std::move(report);
    out.loadApplicationTravel = loadApplicationTravel(build, out.clock);
    out.failures = sim.failures();
    out.stateHash = sim.stateHash();
    return out;
}

}  // namespace

fs::path checkpointPath(const fs::path& dir) {
    return dir / "checkpoint.bin";
}

RunResult runSceneWithCheckpoints(const ScenarioSpec& spec, const RunHooks& hooks) {
    // Without corrosion a scene is one relaxation: nothing to checkpoint or report.
    if (!spec.corrosion) return runScene(spec);
    Header header;
    header.scenarioPath = spec.file.string();
    if (spec.output.checkpointInterval > 0.0) header.scenarioText = readText(spec.file);
    BuiltScene scene = buildScene(spec);
    header.build = scene.report;
    const corrosion::ClockSettings clock = clockWithHooks(spec, header, hooks);
    corrosion::ClockReport report = corrosion::runClock(scene.sim, *spec.corrosion, clock);
    return resultOf(scene.report, scene.sim, std::move(report));
}

namespace {

/// A checkpoint file read and checked up to its two library records, which follow in `body`.
struct CheckpointFile {
    fs::path path;
    Header header;
    std::istringstream body;
    ScenarioError bad(const std::string& why) const {
        return ScenarioError(path.string() + ": " + why);
    }
};

void openCheckpoint(const fs::path& dir, CheckpointFile& f) {
    f.path = checkpointPath(dir);
    const fs::path& path = f.path;
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw ScenarioError(path.string() + ": no checkpoint to resume from");
        std::ostringstream os;
        os << in.rdbuf();
        bytes = os.str();
    }
    const auto bad = [&](const std::string& why) {
        return ScenarioError(path.string() + ": " + why);
    };
    if (bytes.size() < 24) throw bad("not an agedem checkpoint (too short)");
    const std::string body = bytes.substr(0, bytes.size() - 8);
    {
        std::istringstream tail(bytes.substr(bytes.size() - 8));
        if (engine::BinaryReader(tail).u64() != fnv1a(body))
            throw bad("corrupt checkpoint (checksum mismatch)");
    }
    f.body.str(body);
    engine::BinaryReader r(f.body);
    try {
        if (r.u64() != kMagic) throw bad("not an agedem checkpoint");
        const std::uint64_t version = r.u64();
        if (version != kVersion)
            throw bad("checkpoint version " + std::to_string(version) +
                      " (this agedem reads version " + std::to_string(kVersion) + ")");
        f.header.scenarioPath = r.text();
        f.header.scenarioText = r.text();
        f.header.build = readBuild(r);
    } catch (const engine::ParameterError& e) {
        throw bad(e.what());
    }
}

/// The simulation and the clock state that follow the header; record errors name the file.
std::pair<engine::Simulation, corrosion::ClockResumeState> readRecords(CheckpointFile& f) {
    try {
        engine::Simulation sim = engine::Simulation::loadState(f.body);
        corrosion::ClockResumeState state = corrosion::ClockResumeState::load(f.body);
        if (f.body.peek() != std::char_traits<char>::eof()) throw f.bad("trailing bytes");
        return {std::move(sim), std::move(state)};
    } catch (const engine::ParameterError& e) {
        throw f.bad(e.what());
    }
}

}  // namespace

CheckpointStatus readCheckpointStatus(const fs::path& dir) {
    CheckpointFile f;
    openCheckpoint(dir, f);
    auto [sim, state] = readRecords(f);
    CheckpointStatus s;
    s.time = state.time;
    s.endTime = state.endTime;
    s.failures = sim.failures().size() - state.failuresAfterLoad;
    if (sim.hasServo())
        s.convergence = (sim.wall(sim.servo().wall).point - state.platen0).dot(state.normal);
    s.wallSeconds = state.report.wallSeconds;
    s.samples = state.report.samples;
    return s;
}

ResumedRun resumeScene(const fs::path& dir, const RunHooks& hooks) {
    CheckpointFile f;
    openCheckpoint(dir, f);
    const auto bad = [&](const std::string& why) { return f.bad(why); };
    const Header& header = f.header;
    std::istringstream& is = f.body;
    ResumedRun out;
    try {
        out.spec = parseScenarioText(header.scenarioText, header.scenarioPath);
    } catch (const ScenarioError& e) {
        throw bad(std::string("the scenario it holds: ") + e.what());
    }
    if (hooks.adjustSpec) hooks.adjustSpec(out.spec);
    out.spec.output.dir = dir;
    if (!out.spec.corrosion) throw bad("the scenario it holds has no [corrosion]");
    try {
        engine::Simulation sim = engine::Simulation::loadState(is);
        const corrosion::ClockResumeState state = corrosion::ClockResumeState::load(is);
        if (is.peek() != std::char_traits<char>::eof()) throw bad("trailing bytes");
        // The checkpoint holds the thread count of the interrupted run; the resumed one uses
        // what its spec asks for now (a calibration's threads_per_run, another machine's cores).
        sim.setThreads(out.spec.threads);
        const corrosion::ClockSettings clock = clockWithHooks(out.spec, header, hooks);
        corrosion::ClockReport report =
            corrosion::resumeClock(sim, *out.spec.corrosion, clock, state);
        out.run = resultOf(header.build, sim, std::move(report));
    } catch (const engine::ParameterError& e) {
        const std::string what = e.what();
        // Record errors name the checkpoint; anything else is the run's own error.
        if (what.starts_with("checkpoint:")) throw bad(what.substr(12));
        throw;
    }
    return out;
}

RunResult runOrResumeScene(const ScenarioSpec& spec, const RunHooks& hooks, bool& resumed) {
    resumed = false;
    const fs::path dir = spec.output.dir;
    if (fs::exists(checkpointPath(dir))) {
        RunHooks resume = hooks;
        resume.adjustSpec = [&spec](ScenarioSpec& parsed) { parsed = spec; };
        try {
            logger()->info("{}: resuming from its checkpoint", dir.string());
            RunResult run = resumeScene(dir, resume).run;
            resumed = true;
            return run;
        } catch (const ScenarioError& e) {
            // A checkpoint cut short (a full disk) or of a format this agedem cannot read (an
            // older one, or a newer agedem's): the run starts again and writes its own. The
            // unreadable one is kept aside, not overwritten: it may be hours of a run that the
            // agedem which wrote it can still resume. The run's own errors are rethrown.
            if (!std::string(e.what()).starts_with(checkpointPath(dir).string())) throw;
            const fs::path aside = unreadableCheckpointPath(dir);
            fs::rename(checkpointPath(dir), aside);
            logger()->warn("{}; kept as {}, running it again", e.what(), aside.string());
        }
    }
    if (spec.output.checkpointInterval > 0.0) fs::create_directories(dir);
    return runSceneWithCheckpoints(spec, hooks);
}

fs::path unreadableCheckpointPath(const fs::path& dir) {
    return dir / "checkpoint.unreadable.bin";
}

void removeCheckpoint(const fs::path& dir) {
    std::error_code ec;
    fs::remove(checkpointPath(dir), ec);
}

}  // namespace agedem::scene
