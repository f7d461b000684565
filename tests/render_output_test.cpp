// The output cases that render (the render suite runs them, with its leak settings for Mesa):
// two spellings of one file are one output, a poster inside the frames folder is refused, and a
// folder in the way of a frame fails the run before any frame is replaced
// (docs/robustness.md, "Outputs and signals").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "cli_run.hpp"

namespace anemone {
namespace {

namespace fs = std::filesystem;

TEST(Outputs, OtherSpellingsOfOneFileAreOneFile) {
    const fs::path dir = freshFolder("spellings");
    const std::string a = (dir / "a.png").string(), dotA = (dir / "." / "a.png").string();
    const CliRun r = runArgv(
        {"render", scenePath("fig12-hole.toml"), "--size", "32x32", "-o", a, "--poster", dotA});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("the same file as the output"), std::string::npos) << r.output;
    // A poster inside the frames folder would be overwritten by a frame.
    fs::create_directory(dir / "frames");
    const CliRun inside =
        runArgv({"render", scenePath("fig12-hole.toml"), "--size", "32x32", "--frames", "2", "-o",
                 (dir / "frames").string(), "--poster", (dir / "frames/frame_00000.png").string()});
    EXPECT_EQ(inside.exitCode, 2) << inside.output;
    EXPECT_NE(inside.output.find("lies inside the folder"), std::string::npos) << inside.output;
    EXPECT_TRUE(namesIn(dir) == (std::set<std::string>{"frames"}));
    EXPECT_TRUE(namesIn(dir / "frames").empty());
}

TEST(Outputs, AFolderInTheWayOfAFrameFailsTheRunBeforeAnyFrameIsReplaced) {
    const fs::path dir = freshFolder("in-the-way");
    fs::create_directory(dir / "frames");
    std::ofstream(dir / "frames/frame_00000.png") << "old";
    fs::create_directory(dir / "frames/frame_00001.png");
    const CliRun r = runArgv({"render", scenePath("fig12-hole.toml"), "--size", "32x32", "--frames",
                              "2", "-o", (dir / "frames").string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("is a folder in the way of a file"), std::string::npos) << r.output;
    EXPECT_EQ(slurp(dir / "frames/frame_00000.png"), "old");
    EXPECT_FALSE(anyTemporaryIn(dir));
}

}  // namespace
}  // namespace anemone
