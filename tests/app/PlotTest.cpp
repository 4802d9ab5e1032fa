// The figure pictures (docs/outputs.md, "Pictures"): the measured points read from a test table,
// the scripts written from real figure data, and the PNGs drawn when gnuplot is on PATH.
#include <agedem/app/Plot.hpp>
#include <agedem/scene/FigureData.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/test/Blocks.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace agedem::app {
namespace {

namespace fs = std::filesystem;

fs::path scratchDir(const std::string& name) {
    const fs::path dir = fs::path(AGEDEM_BINARY_DIR) / "plot_test_out" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void write(const fs::path& p, const std::string& text) {
    std::ofstream out(p);
    out << text;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Shaped like the project's table of sustained-load tests: comment lines, empty cells for
// withheld measurements.
const char* kTests = R"(# sustained-load tests (made up for this test)
# units: nm, N
test,rms_nm,force_N,convergence_1d_nm,convergence_5d_nm,convergence_20d_nm,role
P,10,1.0,,,,prediction
Q,20,2.0,12,110,330,calibration
R,30,2.0,15,,400,calibration
)";

// A PNG starts with its 8-byte signature.
bool isPng(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    return in && std::string(sig + 1, 3) == "PNG";
}

TEST(Plot, MeasuredConvergenceSkipsWithheldCells) {
    const fs::path dir = scratchDir("measured");
    write(dir / "tests.csv", kTests);
    const auto q = readMeasuredConvergence(dir / "tests.csv", "Q");
    ASSERT_EQ(q.size(), 3u);
    EXPECT_EQ(q[0].days, 1.0);
    EXPECT_EQ(q[0].nm, 12.0);
    EXPECT_EQ(q[1].days, 5.0);
    EXPECT_EQ(q[1].nm, 110.0);
    EXPECT_EQ(q[2].days, 20.0);
    EXPECT_EQ(q[2].nm, 330.0);
    const auto r = readMeasuredConvergence(dir / "tests.csv", "R");
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[1].days, 20.0);
    EXPECT_EQ(r[1].nm, 400.0);
    EXPECT_TRUE(readMeasuredConvergence(dir / "tests.csv", "P").empty());
    EXPECT_THROW(readMeasuredConvergence(dir / "tests.csv", "Z"), std::runtime_error);
    EXPECT_THROW(readMeasuredConvergence(dir / "absent.csv", "Q"), std::runtime_error);
    write(dir / "bad.csv", "test,convergence_1d_nm\nQ,abc\n");
    EXPECT_THROW(readMeasuredConvergence(dir / "bad.csv", "Q"), std::runtime_error);
}

TEST(Plot, GrainConvergenceReadsColumnsByNameAndAddsTheMeasuredPoints) {
    const fs::path dir = scratchDir("grain");
    write(dir / "tests.csv", kTests);
    // Columns in an order of their own, plus one the plot does not use: found by name.
    std::string conv =
        "# a comment line, as the runner writes one\n"
        "failures,contact_nm,time_s,grain_nm,halfgrain_nm\n";
    for (int k = 0; k <= 40; ++k) {
        const double t = k == 0 ? 0.0 : 3600.0 * std::pow(1.25, k);  // s
        const double g = 100.0 * std::log1p(t / 3600.0);             // nm
        conv += std::to_string(k) + "," + scene::formatNumber(0.4 * g) + "," +
                scene::formatNumber(t) + "," + scene::formatNumber(g) + "," +
                scene::formatNumber(0.5 * g) + "\n";
    }
    write(dir / "convergence.csv", conv);
    const bool drawn = plotGrainConvergence(dir, dir / "tests.csv", "Q");
    const std::string gp = slurp(dir / "grain_convergence.gp");
    for (const char* name : {"time_s", "grain_nm", "halfgrain_nm", "contact_nm"})
        EXPECT_NE(gp.find(std::string("column('") + name + "')"), std::string::npos) << name;
    EXPECT_NE(gp.find("grain_measured.csv"), std::string::npos);
    EXPECT_EQ(slurp(dir / "grain_measured.csv"), "time_days,convergence_nm\n1,12\n5,110\n20,330\n");
    EXPECT_EQ(drawn, gnuplotAvailable());
    if (drawn) {
        EXPECT_TRUE(isPng(dir / "grain_convergence.png"));
    }

    // Without the optional columns and measurements the script names neither.
    const fs::path bareDir = scratchDir("grain_bare");
    write(bareDir / "convergence.csv", "time_s,grain_nm\n0,0\n86400,50\n864000,120\n");
    EXPECT_EQ(plotGrainConvergence(bareDir, "", ""), gnuplotAvailable());
    const std::string bare = slurp(bareDir / "grain_convergence.gp");
    EXPECT_EQ(bare.find("halfgrain_nm"), std::string::npos);
    EXPECT_EQ(bare.find("grain_measured.csv"), std::string::npos);
    write(bareDir / "convergence.csv", "time_s,half\n0,0\n");
    EXPECT_THROW(plotGrainConvergence(bareDir, "", ""), std::runtime_error);
    EXPECT_THROW(plotGrainConvergence(scratchDir("grain_none"), "", ""), std::runtime_error);
}

/// Figure data of a real run: a bonded block loaded by the servo lid (start), then a few bonds
/// broken by each cause and relaxed again (end); failures.csv as the runner writes it.
fs::path figureRun(const std::string& name) {
    const fs::path dir = scratchDir(name);
    constexpr double r = 1e-5;  // particle radius, m
    engine::Simulation sim;
    test::buildBondedBlock(sim, 6, 6, 2, r, 4);
    test::addServoPlatens(sim, r, 0.2);
    engine::RelaxSettings rs;
    rs.ratio = 1e-4;
    rs.maxCycles = 200000;
    if (!sim.relax(rs).converged) throw std::runtime_error("figureRun: loading did not converge");
    scene::writePlatenContactsCsv(sim, 1, dir / "platen_contacts_start.csv");
    scene::writeForceChainsCsv(sim, dir / "force_chains_start.csv");
    const engine::FailureCause causes[] = {engine::FailureCause::StressCorrosion,
                                           engine::FailureCause::Shear,
                                           engine::FailureCause::Tension};
    for (engine::BondIndex b = 0; b < 30; b += 3) sim.breakBond(b, causes[b % 9 / 3]);
    if (!sim.relax(rs).converged) throw std::runtime_error("figureRun: relaxation failed");
    scene::writePlatenContactsCsv(sim, 1, dir / "platen_contacts_end.csv");
    scene::writeForceChainsCsv(sim, dir / "force_chains_end.csv");
    std::string f = "bond,particle1,particle2,time_s,cause,sigma_Pa,tau_Pa,radius_m,x_m,y_m,z_m\n";
    for (const auto& e : sim.failures())
        f += std::to_string(e.bond) + "," + std::to_string(e.particle1) + "," +
             std::to_string(e.particle2) + ",0," + std::string(engine::toString(e.cause)) + "," +
             scene::formatNumber(e.sigma) + "," + scene::formatNumber(e.tau) + "," +
             scene::formatNumber(e.radius) + "," + scene::formatNumber(e.position.x()) + "," +
             scene::formatNumber(e.position.y()) + "," + scene::formatNumber(e.position.z()) + "\n";
    scene::writeAtomically(dir / "failures.csv", f);
    return dir;
}

TEST(Plot, ContactPointsFromRealFigureData) {
    const fs::path dir = figureRun("contact_points");
    const bool drawn = plotContactPoints(dir);
    const std::string gp = slurp(dir / "contact_points.gp");
    EXPECT_NE(gp.find("'platen_contacts_start.csv'"), std::string::npos);
    EXPECT_NE(gp.find("'platen_contacts_end.csv'"), std::string::npos);
    EXPECT_NE(gp.find("with circles"), std::string::npos);
    EXPECT_EQ(drawn, gnuplotAvailable());
    if (drawn) {
        EXPECT_TRUE(isPng(dir / "contact_points.png"));
    }
    // One file missing: its panel is empty, the picture still comes. (In a copy, so that the
    // full picture stays in build/plot_test_out for a look.)
    const fs::path part = scratchDir("contact_points_partial");
    fs::copy(dir / "platen_contacts_start.csv", part);
    EXPECT_EQ(plotContactPoints(part), gnuplotAvailable());
    const std::string partial = slurp(part / "contact_points.gp");
    EXPECT_EQ(partial.find("'platen_contacts_end.csv'"), std::string::npos);
    EXPECT_NE(partial.find("no platen_contacts_end.csv"), std::string::npos);
    fs::remove(part / "platen_contacts_start.csv");
    EXPECT_THROW(plotContactPoints(part), std::runtime_error);
}

TEST(Plot, ForceChainsFromRealFigureData) {
    const fs::path dir = figureRun("force_chains");
    const bool drawn = plotForceChains(dir);
    const std::string gp = slurp(dir / "force_chains.gp");
    EXPECT_NE(gp.find("'force_chains_start.csv'"), std::string::npos);
    EXPECT_NE(gp.find("'force_chains_end.csv'"), std::string::npos);
    EXPECT_NE(gp.find("'failures.csv'"), std::string::npos);
    EXPECT_NE(gp.find("stress_corrosion"), std::string::npos);
    EXPECT_NE(gp.find("10 broken bonds"), std::string::npos);
    EXPECT_EQ(drawn, gnuplotAvailable());
    if (drawn) {
        EXPECT_TRUE(isPng(dir / "force_chains.png"));
    }
    const fs::path empty = scratchDir("force_chains_missing");
    fs::copy(dir / "failures.csv", empty);
    EXPECT_THROW(plotForceChains(empty), std::runtime_error);
}

}  // namespace
}  // namespace agedem::app
