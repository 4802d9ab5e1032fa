// `agedem sweep SWEEP.toml [--out DIR]` (Commands.hpp; docs/calibration.md, "Sweeps"): every
// rank runs its round-robin share of the variants, filling its cores, and writes their outputs;
// rank 0 gathers the rows and writes DIR/sweep.csv.
#include "ExitCodes.hpp"
#include "Ranks.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/Sweep.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>

namespace agedem::app {

int sweepCommand(const std::filesystem::path& sweepFile, const std::string& outOverride) {
    Ranks ranks;
    return exitCodeOf(sweepFile.string(), [&] {
        scene::SweepSpec sweep = scene::parseSweepFile(sweepFile);
        if (!outOverride.empty()) scene::setSweepOutDir(sweep, outOverride);
        const std::vector<std::size_t> mine =
            scene::variantsOfRank(sweep.variants.size(), ranks.rank(), ranks.size());
        const CoreSplit split =
            splitCores(ranks.cores(), mine.size(), sweep.concurrent, sweep.threadsPerRun);
        const std::vector<std::string> records =
            runConcurrently(mine.size(), split.concurrent, [&](std::size_t k) {
                return scene::encodeRow(scene::runSweepVariant(sweep, mine[k], split.threads));
            });
        const std::vector<std::string> all = ranks.gather(records);
        if (!ranks.root()) {
            for (const std::string& r : records)
                if (!scene::decodeRow(r).completed) return 1;
            return 0;
        }
        std::vector<scene::SweepRow> rows;
        for (const std::string& r : all) rows.push_back(scene::decodeRow(r));
        std::sort(rows.begin(), rows.end(), [](const scene::SweepRow& a, const scene::SweepRow& b) {
            return a.index < b.index;
        });
        scene::measureAgainstReferences(sweep, rows);
        std::filesystem::create_directories(sweep.outDir);
        scene::writeAtomically(sweep.outDir / "sweep.csv", scene::sweepTable(rows, sweep.times));
        const std::string summaryText = scene::sweepSummary(sweep, rows);
        scene::writeAtomically(sweep.outDir / "sweep_summary.json", summaryText);
        int failed = 0;
        for (const scene::SweepRow& r : rows) {
            std::cout << "agedem: sweep: " << r.name << ": "
                      << (r.completed ? "completed" : "FAILED (" + r.message + ")")
                      << ", final convergence " << r.finalConvergence << " m, " << r.failures
                      << " failures, " << r.relaxations << " relaxations, "
                      << scene::formatNumber(r.wallSeconds) << " s"
                      << (r.kept ? " (kept from an earlier call)" : "") << "\n";
            failed += r.completed ? 0 : 1;
        }
        for (const scene::SweepRow& r : rows) {
            const scene::ReferenceDifference& d = r.againstReference;
            if (d.reference.empty()) continue;
            std::cout << "agedem: sweep: " << r.name << " against " << d.reference << ": ";
            if (d.commonSamples == 0)
                std::cout << "no shared sample (the reference did not complete, or its row was "
                             "kept by an agedem that did not record samples: delete its "
                             "row.json to run it again)\n";
            else
                std::cout << "largest difference " << 100.0 * d.largest << " % (at " << d.largestAt
                          << " s), " << 100.0 * d.atEnd
                          << " % at the reference's end, of its final convergence, over "
                          << d.commonSamples << " samples\n";
        }
        // The spread over the variants at each exact output time (seed variants: what the
        // microstructure alone causes).
        const nlohmann::json summary = nlohmann::json::parse(summaryText);
        for (const auto& at : summary["at_times"])
            if (at["count"].get<int>() > 0)
                std::cout << "agedem: sweep: at " << at["time_s"].get<double>()
                          << " s: " << at["mean_m"].get<double>() << " m +- "
                          << at["sd_m"].get<double>() << " (" << at["min_m"].get<double>() << " to "
                          << at["max_m"].get<double>() << ", " << at["count"].get<int>()
                          << " variants)\n";
        std::cout << "agedem: sweep: " << rows.size() << " variants on " << ranks.size()
                  << (ranks.size() == 1 ? " process" : " MPI ranks") << " (" << split.concurrent
                  << " at once x " << split.threads << " threads per process); table in "
                  << (sweep.outDir / "sweep.csv").string() << "\n";
        if (failed) std::cerr << "agedem: sweep: " << failed << " variant(s) did not complete\n";
        return failed ? 1 : 0;
    });
}

}  // namespace agedem::app
