#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <agedem/app/Commands.hpp>

namespace agedem::app {
namespace {

namespace fs = std::filesystem;

fs::path scratchDir(const std::string& name) {
    const fs::path dir = fs::path(AGEDEM_BINARY_DIR) / "surface_test_out" / name;
    fs::remove_all(dir);
    return dir;
}

TEST(SurfaceCommand, WritesStatsCsvAndScript) {
    SurfaceCommandOptions o;
    o.grid = 128;
    o.seed = 3;
    o.outDir = scratchDir("basic").string();
    o.plots = false;  // keep the unit suite fast and independent of gnuplot
    ASSERT_EQ(runSurfaceCommand(o), 0);
    std::ifstream in(fs::path(o.outDir) / "surface_stats.json");
    ASSERT_TRUE(in.good());
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_NEAR(j["rms_m"].get<double>(), 621e-9, 1e-10 * 621e-9);
    EXPECT_NEAR(j["hurst_fit"].get<double>(), 0.8, 1e-4);
    EXPECT_NEAR(j["mean_m"].get<double>(), 0.0, 1e-12 * 621e-9);
    EXPECT_EQ(j["grid"].get<int>(), 128);
    EXPECT_EQ(j["seed"].get<int>(), 3);
    EXPECT_GT(j["c0"].get<double>(), 0.0);
    EXPECT_NEAR(j["c0_fit"].get<double>() / j["c0"].get<double>(), 1.0, 1e-3);
    EXPECT_NEAR(j["qs_per_m"].get<double>(), 3.141592653589793 * 128 / 50e-6, 1.0);
    EXPECT_GT(j["rms_slope"].get<double>(), 0.0);
    EXPECT_GT(j["crop"]["rms_m"].get<double>(), 0.0);
    for (const char* f :
         {"psd.csv", "psd_upper20.csv", "bac.csv", "height_map.dat", "surface.gp"}) {
        EXPECT_TRUE(fs::exists(fs::path(o.outDir) / f)) << f;
    }
}

TEST(SurfaceCommand, CropTargetAndBadParameters) {
    SurfaceCommandOptions o;
    o.grid = 64;
    o.outDir = scratchDir("crop").string();
    o.plots = false;
    o.rmsTarget = surface::RmsTarget::Crop;
    o.cropRadius = 20e-6;
    ASSERT_EQ(runSurfaceCommand(o), 0);
    std::ifstream in(fs::path(o.outDir) / "surface_stats.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_NEAR(j["crop"]["rms_m"].get<double>(), 621e-9, 1e-9 * 621e-9);
    EXPECT_EQ(j["rms_target_applies_to"].get<std::string>(), "crop");

    o.hurst = 1.3;
    o.outDir = scratchDir("bad").string();
    EXPECT_EQ(runSurfaceCommand(o), 2);
    EXPECT_FALSE(fs::exists(fs::path(o.outDir) / "surface_stats.json"));
}

}  // namespace
}  // namespace agedem::app
