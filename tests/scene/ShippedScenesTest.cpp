// Every scene shipped in scenarios/ parses into a valid ScenarioSpec, every grain test into two
// components that sample the same times; the sweeps (scenarios/sweeps/) and calibrations
// (scenarios/calibration/) parse with their own parsers, which also parse every scene they
// would run.
#include <agedem/scene/Calibration.hpp>
#include <agedem/scene/GrainTest.hpp>
#include <agedem/scene/ScenarioParser.hpp>
#include <agedem/scene/Sweep.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

using namespace agedem::scene;
namespace fs = std::filesystem;

namespace {

const fs::path kSweeps = fs::path(AGEDEM_SHIPPED_SCENES_DIR) / "sweeps";
const fs::path kCalibrations = fs::path(AGEDEM_SHIPPED_SCENES_DIR) / "calibration";

bool under(const fs::path& file, const fs::path& dir) {
    const auto rel = file.lexically_relative(dir);
    return !rel.empty() && *rel.begin() != "..";
}

bool isSweepOrCalibration(const fs::path& file) {
    return under(file, kSweeps) || under(file, kCalibrations);
}

std::vector<fs::path> tomlFilesIn(const fs::path& dir) {
    std::vector<fs::path> out;
    for (const auto& entry : fs::recursive_directory_iterator(dir))
        if (entry.is_regular_file() && entry.path().extension() == ".toml")
            out.push_back(entry.path());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

TEST(ShippedScenes, EveryShippedSweepParsesWithEveryVariant) {
    const auto files = tomlFilesIn(kSweeps);
    ASSERT_GE(files.size(), 1u) << "scenarios/sweeps/example.toml";
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        SweepSpec s;
        ASSERT_NO_THROW(s = parseSweepFile(file));
        EXPECT_FALSE(s.variants.empty());
        // One parsed scene, or one parsed grain test, per variant.
        EXPECT_EQ(s.onGrainTests() ? s.tests.size() : s.scenes.size(), s.variants.size());
    }
}

TEST(ShippedScenes, EveryShippedCalibrationParses) {
    const auto files = tomlFilesIn(kCalibrations);
    ASSERT_GE(files.size(), 1u) << "scenarios/calibration/example.toml";
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        CalibrationSpec s;
        ASSERT_NO_THROW(s = parseCalibrationFile(file));
        EXPECT_FALSE(s.seeds.empty());
        EXPECT_TRUE(s.beta1Fitted || !s.parameters.empty());
    }
}

TEST(ShippedScenes, EveryShippedSceneParsesIntoAValidSpec) {
    std::vector<fs::path> scenes;
    for (const auto& entry : fs::recursive_directory_iterator(AGEDEM_SHIPPED_SCENES_DIR))
        if (entry.is_regular_file() && entry.path().extension() == ".toml" &&
            !isSweepOrCalibration(entry.path()))
            scenes.push_back(entry.path());
    std::sort(scenes.begin(), scenes.end());
    ASSERT_GE(scenes.size(), 4u) << "scenarios/ has testD.toml, quick/ and paper/";
    int tests = 0;
    for (const fs::path& file : scenes) {
        SCOPED_TRACE(file.string());
        if (isGrainTestFile(file)) {
            GrainTestSpec g;
            ASSERT_NO_THROW(g = parseGrainTestFile(file));
            EXPECT_EQ(g.halfGrain.clock.outputTimes, g.contact.clock.outputTimes);
            EXPECT_EQ(g.halfGrain.geometry.shape, Shape::Hemisphere);
            EXPECT_EQ(g.contact.geometry.shape, Shape::Cylinder);
            EXPECT_TRUE(g.contact.lateral.has_value());
            EXPECT_FALSE(g.test.empty());
            ++tests;
            continue;
        }
        ScenarioSpec spec;
        ASSERT_NO_THROW(spec = parseScenarioFile(file));
        EXPECT_EQ(spec.file, file);
        EXPECT_FALSE(spec.name.empty());
        EXPECT_GT(spec.platen.force, 0.0);
        EXPECT_FALSE(spec.clock.outputTimes.empty());
        if (spec.corrosion) {
            EXPECT_NO_THROW(spec.corrosion->validate());
            EXPECT_NO_THROW(spec.clock.validate());
        }
    }
    // The paper's Tests A-E at paper resolution and the quick variants of B and E.
    EXPECT_GE(tests, 7);
    for (const char* name : {"testA", "testB", "testC", "testD", "testE"})
        EXPECT_TRUE(fs::exists(fs::path(AGEDEM_SHIPPED_SCENES_DIR) / (std::string(name) + ".toml")))
            << name;
}
