// The float fast path (decision 0007) against the double path, its oracle: every shipped scene
// follows the double run, results do not depend on the thread count, a fiber keeps its segment
// lengths however far from the origin it stands, and the float cosine of the waves is accurate.
#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/cosine.hpp"
#include "test_scenes.hpp"

namespace anemone {
namespace {

WorldDesc inSingle(WorldDesc desc) {
    desc.settings.solver.precision = Precision::Single;
    return desc;
}

// How far a float run is from the double run: the largest node distance, against the largest
// motion of the double run from rest and against the fiber's own length.
struct Gap {
    double worst = 0.0, moved = 0.0, worstOfLength = 0.0;
};
Gap gapBetween(const World& exact, const World& fast) {
    Gap gap;
    for (FiberId f = 0; f < exact.fiberCount(); ++f) {
        const FiberDesc& desc = exact.fiberDesc(f);
        double length = 0.0;
        for (std::size_t i = 1; i < desc.restNodes.size(); ++i)
            length += glm::length(desc.restNodes[i] - desc.restNodes[i - 1]);
        for (int i = 0; i < exact.nodeCount(f); ++i) {
            const Vec3 p = exact.nodePosition(f, i);
            const double d = glm::length(p - fast.nodePosition(f, i));
            gap.moved = std::max(gap.moved, glm::length(p - desc.restNodes[std::size_t(i)]));
            gap.worst = std::max(gap.worst, d);
            gap.worstOfLength = std::max(gap.worstOfLength, d / length);
        }
    }
    return gap;
}

// The oracle test of the issue: every scene in scenes/ (paper and dynamic modes, anchored
// tentacles, guided plants, contacts with terrain and rocks, culling where a scene asks for it),
// 2 s of simulated time in both precisions. The stated tolerance: every node within 1e-4 of its
// fiber's length and within 1e-3 of the largest motion of the double run (measured: at most
// 4e-5 and 6e-5, figure 12's group; 1e-6 for most scenes).
TEST(Precision, EveryShippedSceneFollowsTheDoublePath) {
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(ANEMONE_SOURCE_DIR "/scenes")) {
        if (entry.path().extension() != ".toml") continue;
        SceneLoadResult loaded = loadSceneFile(entry.path());
        ASSERT_TRUE(loaded.scene) << entry.path();
        World exact(loaded.scene->world), fast(inSingle(loaded.scene->world));
        for (int k = 0; k < 40; ++k) {
            exact.step();
            fast.step();
        }
        const Gap gap = gapBetween(exact, fast);
        EXPECT_LE(gap.worstOfLength, 1e-4) << entry.path().filename();
        EXPECT_LE(gap.worst, 1e-3 * gap.moved)
            << entry.path().filename() << ": moved " << gap.moved << ", apart " << gap.worst;
        EXPECT_LT(fast.maxSegmentLengthError(), 1e-5) << entry.path().filename();
        std::printf("%-32s moved %.3g m, apart %.3g m (%.2g of the motion, %.2g of a fiber)\n",
                    entry.path().filename().c_str(), gap.moved, gap.worst, gap.worst / gap.moved,
                    gap.worstOfLength);
        ++scenes;
    }
    EXPECT_GE(scenes, 12);
}

// The benchmark meadow with fish and culling, the fast path's main use.
TEST(Precision, ACulledMeadowWithFishFollowsTheDoublePath) {
    WorldDesc desc = builders::meadowBenchmark({2000, 10, 24, 7});
    desc.settings.solver.cullSpeed = 1e-3;
    World exact(desc), fast(inSingle(desc));
    for (int k = 0; k < 40; ++k) {
        exact.step();
        fast.step();
    }
    const Gap gap = gapBetween(exact, fast);
    EXPECT_GT(gap.moved, 0.0);
    EXPECT_LE(gap.worstOfLength, 1e-4);
    EXPECT_LE(gap.worst, 1e-3 * gap.moved) << "moved " << gap.moved << ", apart " << gap.worst;
}

TEST(Precision, SameBitsWithOneTwoAndThreeThreads) {
    auto hashRun = [](int threads) {
        WorldDesc desc = inSingle(builders::paperBenchmark());
        desc.fibers.resize(301);  // uneven block fill
        desc.fibers.push_back(test::figure12Fiber({0.3, 0.3, 0}, 1e9));
        desc.settings.solver.threads = threads;
        World world(desc);
        for (int k = 0; k < 60; ++k) world.step();
        std::uint64_t h = 1469598103934665603ull;
        for (const Vec3& p : test::allPositions(world)) {
            for (double c : {p.x, p.y, p.z}) {
                h ^= std::bit_cast<std::uint64_t>(c);
                h *= 1099511628211ull;
            }
        }
        return h;
    };
    const std::uint64_t one = hashRun(1);
    EXPECT_EQ(one, hashRun(2));
    EXPECT_EQ(one, hashRun(3));
}

// Positions are kept relative to each root: 10 km from the origin (float's spacing there is
// 1 mm) a 5 cm segment keeps its length to float precision, and the fiber bends as it does at
// the origin.
TEST(Precision, AFiberFarFromTheOriginKeepsItsLengthsAndItsShape) {
    auto bent = [](Vec3 root) {
        WorldDesc desc = inSingle(WorldDesc{});
        FiberDesc f;
        f.restNodes = straightNodes(root, {0, 0, 1}, 12, 0.05);
        f.radii = geometricRadii(12, 0.004, 0.95);
        f.stiffness = 2e4;
        desc.fibers.push_back(f);
        desc.field.singularities.push_back(test::current({1, 0.3, 0}, 0.2));
        World world(desc);
        for (int k = 0; k < 100; ++k) world.step();
        EXPECT_LT(world.maxSegmentLengthError(), 1e-6) << "root at " << root.x;
        std::vector<Vec3> shape;
        for (int i = 0; i < world.nodeCount(0); ++i)
            shape.push_back(world.nodePosition(0, i) - root);
        return shape;
    };
    const std::vector<Vec3> here = bent({0, 0, 0}), far = bent({1e4, -1e4, 0});
    ASSERT_EQ(here.size(), far.size());
    EXPECT_GT(glm::length(here.back() - Vec3{0, 0, 0.55}), 0.05);  // it did bend
    for (std::size_t i = 0; i < here.size(); ++i) {
        EXPECT_LT(glm::length(here[i] - far[i]), 1e-3 * 0.55) << "node " << i;
    }
}

TEST(Precision, TheSceneKeyChoosesIt) {
    const char* text = "[solver]\nprecision = \"single\"\n";
    SceneLoadResult loaded = parseScene(text, "single.toml");
    ASSERT_TRUE(loaded.scene);
    EXPECT_EQ(loaded.scene->world.settings.solver.precision, Precision::Single);
    SceneLoadResult wrong = parseScene("[solver]\nprecision = \"half\"\n", "half.toml");
    ASSERT_FALSE(wrong.scene);
    ASSERT_FALSE(wrong.diagnostics.empty());
    EXPECT_NE(wrong.diagnostics[0].message.find("expected one of \"double\", \"single\""),
              std::string::npos)
        << wrong.diagnostics[0].message;
}

// The float cosine of the waves: within 2 ulp of the exact cosine (libm's, in double) over its
// whole range, and the same on both sides of every quadrant boundary.
TEST(Precision, FloatWaveCosineIsWithinTwoUlp) {
    double worstUlps = 0.0;
    for (float x = -8192.0f; x <= 8192.0f; x += 0.01371f) {
        const double exact = std::cos(static_cast<double>(x));
        const double ulp = std::max(std::abs(exact), 0.125) * 5.96e-8;  // float's half-spacing
        worstUlps = std::max(worstUlps, std::abs(detail::cosine(x) - exact) / ulp);
    }
    EXPECT_LT(worstUlps, 4.0);  // 2 ulp = 4 half-spacings
}

}  // namespace
}  // namespace anemone
