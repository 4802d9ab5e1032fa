#include "ExitCodes.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/app/Plot.hpp>
#include <agedem/scene/Compare.hpp>
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/ScenarioParser.hpp>

#include <iomanip>
#include <iostream>

namespace agedem::app {

namespace {

void printTable(const scene::Comparison& c) {
    // The error of every run is against the reference converged in both knobs, and splits
    // into the part the equilibrium tolerance causes and the part the clock causes.
    std::cout << "reference: " << c.ladder.front().setting << "; clock ladders at the scene's "
              << "tolerance (" << c.sceneTolerance.label() << ")\n";
    std::cout << std::left << std::setw(10) << "clock" << std::setw(66) << "setting"
              << std::setw(10) << "wall_s" << std::setw(13) << "relaxations" << std::setw(10)
              << "failures" << std::setw(14) << "max_conv_err" << std::setw(12) << "relax_err"
              << std::setw(12) << "clock_err"
              << "fail_time_err\n";
    for (const auto& r : c.ladder) {
        std::cout << std::left << std::setw(10) << r.clock << std::setw(66) << r.setting
                  << std::setw(10) << std::setprecision(4) << r.clockSeconds() << std::setw(13)
                  << r.result.clock.relaxations << std::setw(10) << r.result.failures.size()
                  << std::setw(14) << r.maxConvergenceError << std::setw(12) << r.relaxError
                  << std::setw(12) << r.clockError << r.failureTimeError << "\n";
    }
}

void printRatios(const scene::Comparison& c) {
    for (const scene::EqualAccuracy& e : c.ratios) {
        if (!e.found()) {
            std::cout << e.key << ": no run of one clock reached 1 % of the reference\n";
            continue;
        }
        std::cout << "at clock_error <= 1 % (equal tolerance): event ("
                  << c.ladder[*e.event].setting << ") vs "
                  << "stepped (" << c.ladder[*e.stepped].setting << "): " << e.relaxationRatio
                  << "x fewer relaxations, " << e.wallRatio << "x less wall time\n";
    }
}

}  // namespace

int compareCommand(const std::filesystem::path& sceneFile, const std::filesystem::path& outDir,
                   bool quick) {
    return exitCodeOf(sceneFile.string(), [&] {
        if (scene::isGrainTestFile(sceneFile)) {
            // A grain test: its components are independent models, compared one by one with the
            // test's output times (outDir/halfgrain, outDir/contact).
            const scene::GrainTestSpec test = scene::parseGrainTestFile(sceneFile);
            for (const auto& [name, spec] :
                 {std::pair<const char*, const scene::ScenarioSpec*>{"halfgrain", &test.halfGrain},
                  {"contact", &test.contact}}) {
                const std::filesystem::path dir = outDir / name;
                std::cout << "agedem compare: " << test.name << ", component " << name << " ("
                          << spec->file.string() << ")\n";
                const scene::Comparison c = scene::runComparison(*spec, quick, dir);
                printTable(c);
                printRatios(c);
                plotComparison(dir);
            }
            return 0;
        }
        const scene::ScenarioSpec spec = scene::parseScenarioFile(sceneFile);
        const scene::Comparison c = scene::runComparison(spec, quick, outDir);
        printTable(c);
        printRatios(c);
        // Error against wall time, both clocks (gnuplot, when available).
        plotComparison(outDir);
        return 0;
    });
}

}  // namespace agedem::app
