// The command line before CLI11: `agedem [GLOBAL OPTIONS] SCENE.toml` means `run SCENE.toml`.
#include <agedem/app/Arguments.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace agedem::app {
namespace {

using Args = std::vector<std::string>;

TEST(SceneShortcut, InsertsRunBeforeTheScene) {
    EXPECT_EQ(expandSceneShortcut({"agedem", "scenarios/testD.toml"}),
              (Args{"agedem", "run", "scenarios/testD.toml"}));
    EXPECT_EQ(expandSceneShortcut({"agedem", "scenarios/testD.toml", "--out", "out/d"}),
              (Args{"agedem", "run", "scenarios/testD.toml", "--out", "out/d"}));
}

TEST(SceneShortcut, GlobalOptionsMayComeFirst) {
    EXPECT_EQ(expandSceneShortcut({"agedem", "--log", "debug", "scenarios/testD.toml"}),
              (Args{"agedem", "--log", "debug", "run", "scenarios/testD.toml"}));
    EXPECT_EQ(expandSceneShortcut({"agedem", "--log=warn", "scenarios/testD.toml", "--out", "d"}),
              (Args{"agedem", "--log=warn", "run", "scenarios/testD.toml", "--out", "d"}));
}

TEST(SceneShortcut, LeavesEverythingElseAlone) {
    for (const Args& args : {Args{"agedem"}, Args{"agedem", "--help"}, Args{"agedem", ".toml"},
                             Args{"agedem", "run", "scenarios/testD.toml"},
                             Args{"agedem", "--log", "debug", "run", "scenarios/testD.toml"},
                             Args{"agedem", "compare", "scene.toml", "--out", "d"},
                             Args{"agedem", "--log", "scene.toml"},  // the level, not a scene
                             Args{"agedem", "surface", "--out", "x.toml"}})
        EXPECT_EQ(expandSceneShortcut(args), args);
}

TEST(SceneShortcut, TheBinaryTakesGlobalOptionsBeforeTheScene) {
    // A missing scene is bad input (2) with a one-line message naming it; before the fix the
    // shortcut saw only argv[1] and CLI11 answered "A subcommand is required".
    const std::filesystem::path log =
        std::filesystem::temp_directory_path() / "agedem_test_shortcut.txt";
    const std::string cmd = std::string(AGEDEM_BINARY_DIR) +
                            "/agedem --log debug /nonexistent/scene.toml > " + log.string() +
                            " 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2);
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_NE(ss.str().find("/nonexistent/scene.toml: cannot open scenario file"),
              std::string::npos)
        << ss.str();
    EXPECT_EQ(ss.str().find("subcommand"), std::string::npos) << ss.str();
}

}  // namespace
}  // namespace agedem::app
