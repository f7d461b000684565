// The double path against its own recorded past: every shipped scene, 40 steps, a sample of node
// positions recorded by scripts/record-regression. The precision test compares float with double;
// this one catches a change that would move both (a refactor of the shared kernels). A deliberate
// change of results re-records the files in the same commit.
#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace anemone {
namespace {

struct Recorded {
    FiberId fiber;
    int node;
    Vec3 position;
};

std::vector<Recorded> readRecording(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    std::vector<Recorded> out;
    while (std::getline(in, line)) {
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream fields(line);
        Recorded r{};
        fields >> r.fiber >> r.node >> r.position.x >> r.position.y >> r.position.z;
        if (fields) out.push_back(r);
    }
    return out;
}

// Tolerance: 1e-9 of the largest recorded motion, room for another compiler's roundings (fused
// multiply-adds with -march=native or not) but not for a change of the equations: the last
// refactor, which moved no equation, stayed within 4e-14.
TEST(Regression, ShippedScenesMatchTheirRecordedRuns) {
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(ANEMONE_SOURCE_DIR "/scenes")) {
        if (entry.path().extension() != ".toml") continue;
        const std::filesystem::path recording = std::filesystem::path(ANEMONE_SOURCE_DIR) /
                                                "tests/data/regression" /
                                                (entry.path().stem().string() + ".csv");
        ASSERT_TRUE(std::filesystem::exists(recording))
            << recording << " is missing: run scripts/record-regression";
        const std::vector<Recorded> recorded = readRecording(recording);
        ASSERT_FALSE(recorded.empty()) << recording;
        SceneLoadResult loaded = loadSceneFile(entry.path());
        ASSERT_TRUE(loaded.scene) << entry.path();
        World world(loaded.scene->world);
        for (int k = 0; k < 40; ++k) world.step();
        double moved = 0.0, apart = 0.0;
        for (const Recorded& r : recorded) {
            const Vec3 rest = world.fiberDesc(r.fiber).restNodes[std::size_t(r.node)];
            moved = std::max(moved, glm::length(r.position - rest));
            apart = std::max(apart, glm::length(world.nodePosition(r.fiber, r.node) - r.position));
        }
        EXPECT_GT(moved, 0.0) << entry.path().filename();
        EXPECT_LE(apart, 1e-9 * moved)
            << entry.path().filename() << ": moved " << moved << ", apart " << apart;
        ++scenes;
    }
    EXPECT_GE(scenes, 12);
}

}  // namespace
}  // namespace anemone
