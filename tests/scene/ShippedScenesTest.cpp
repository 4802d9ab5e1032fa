// Every scene shipped in scenarios/ parses into a valid ScenarioSpec.
#include <agedem/scene/ScenarioParser.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

using namespace agedem::scene;
namespace fs = std::filesystem;

TEST(ShippedScenes, EveryShippedSceneParsesIntoAValidSpec) {
    std::vector<fs::path> scenes;
    for (const auto& entry : fs::recursive_directory_iterator(AGEDEM_SHIPPED_SCENES_DIR))
        if (entry.is_regular_file() && entry.path().extension() == ".toml")
            scenes.push_back(entry.path());
    std::sort(scenes.begin(), scenes.end());
    ASSERT_GE(scenes.size(), 4u) << "scenarios/ has testD.toml, quick/ and paper/";
    for (const fs::path& file : scenes) {
        SCOPED_TRACE(file.string());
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
}
