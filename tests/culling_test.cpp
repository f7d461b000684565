// Culling (docs/paper-map.md#culling): the cut field stays within its documented bound of the exact
// one, changes continuously as a singularity's reach sweeps past (nothing pops), leaves the exact
// path alone when off, and does not depend on the thread count.
#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <filesystem>
#include <random>

#include "test_scenes.hpp"

namespace anemone {
namespace {

FlowField manyFish(int count, std::uint32_t seed) {
    FlowField field;
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> place(-3.0, 3.0), strength(1e-4, 5e-3);
    for (int i = 0; i < count; ++i) {
        const auto kind = i % 3 == 0   ? SingularityKind::Source
                          : i % 3 == 1 ? SingularityKind::Hole
                                       : SingularityKind::Whirlwind;
        Singularity s = test::local(kind, {place(random), place(random), 0.3 * place(random)},
                                    strength(random), 0.3);
        s.axis = Vec3(0.2, 0.1, 1.0);
        field.singularities.push_back(s);
    }
    field.singularities.push_back(test::current({1, 0, 0}, 0.05));
    return field;
}

TEST(Culling, TheCutFieldIsWithinFourTimesTheCutOffPerSingularity) {
    const int count = 60;
    const FieldSnapshot snapshot = manyFish(count, 7).snapshot(1.0);
    std::mt19937 random(3);
    std::uniform_real_distribution<double> place(-4.0, 4.0);
    for (double cut : {1e-4, 1e-3, 1e-2}) {
        double worst = 0.0, largest = 0.0;
        for (int k = 0; k < 20000; ++k) {
            const Vec3 p{place(random), place(random), 0.3 * place(random)};
            const Vec3 exact = sampleVelocity(snapshot, p);
            const double error = glm::length(sampleVelocity(snapshot, p, cut) - exact);
            worst = std::max(worst, error);
            largest = std::max(largest, glm::length(exact));
        }
        EXPECT_LE(worst, 4.0 * cut * count) << "cut-off " << cut;
        EXPECT_GT(worst, 0.0) << "culling must actually cut something at " << cut;
        if (cut <= 1e-3) {
            EXPECT_GT(largest, 10.0 * worst) << "the cut is small against the field, at " << cut;
        }
    }
    // Off is the exact field, bit for bit.
    const Vec3 p{0.3, -0.2, 0.1};
    EXPECT_EQ(sampleVelocity(snapshot, p, 0.0), sampleVelocity(snapshot, p));
}

TEST(Culling, NothingPopsAsAFishCrossesItsReach) {
    // A Hole moving away from a point in tiny steps: the field there falls smoothly to zero
    // through the window, with no jump larger than the exact field's own change per step.
    const double cut = 1e-3, phi = 2e-3;
    const double reach = std::sqrt(phi / cut);  // 1.414 m
    double previous = -1.0, largestJump = 0.0;
    const int steps = 20000;
    for (int k = 0; k <= steps; ++k) {
        const double d = 0.2 + 1.5 * reach * k / steps;
        FlowField field;
        field.singularities.push_back(test::local(SingularityKind::Hole, {d, 0, 0}, phi, 0.3));
        const double v = glm::length(sampleVelocity(field.snapshot(0.0), {0, 0, 0}, cut));
        if (previous >= 0.0) largestJump = std::max(largestJump, std::abs(v - previous));
        previous = v;
        if (d >= reach) {
            EXPECT_EQ(v, 0.0) << "beyond the reach, at " << d;
        }
        if (d <= 0.5 * reach) {
            EXPECT_DOUBLE_EQ(v, phi / (phi / 0.3 + d * d)) << "inside half the reach, exact";
        }
    }
    // The exact field changes by up to 2 phi / d^3 * (step) near d = 0.2: about 3.5e-3 here.
    const double step = 1.5 * reach / steps;
    EXPECT_LT(largestJump, 2.0 * phi / (0.2 * 0.2 * 0.2) * step * 1.01);
}

WorldDesc meadowWithFish(double cullSpeed, int threads) {
    WorldDesc desc = builders::meadowBenchmark({400, 8, 24, 5});
    desc.settings.solver.cullSpeed = cullSpeed;
    desc.settings.solver.threads = threads;
    return desc;
}

TEST(Culling, FibersMoveAlmostAsWithTheExactField) {
    World exact(meadowWithFish(0.0, 0)), culled(meadowWithFish(1e-3, 0));
    double moved = 0.0, difference = 0.0;
    for (int k = 0; k < 40; ++k) {
        exact.step();
        culled.step();
    }
    for (FiberId f = 0; f < exact.fiberCount(); ++f) {
        const int top = exact.nodeCount(f) - 1;
        moved = std::max(
            moved, glm::length(exact.nodePosition(f, top) - exact.fiberDesc(f).restNodes.back()));
        difference = std::max(
            difference, glm::length(exact.nodePosition(f, top) - culled.nodePosition(f, top)));
    }
    EXPECT_GT(moved, 0.01);              // the fish and the current bend the blades
    EXPECT_LT(difference, 0.1 * moved);  // culling changes the answer only a little
    EXPECT_GT(difference, 0.0);          // ... but it did cut
}

TEST(Culling, SameBitsWithOneAndTwoThreads) {
    World one(meadowWithFish(1e-3, 1)), two(meadowWithFish(1e-3, 2));
    for (int k = 0; k < 20; ++k) {
        one.step();
        two.step();
    }
    for (FiberId f = 0; f < one.fiberCount(); ++f) {
        for (int i = 0; i < one.nodeCount(f); ++i) {
            ASSERT_EQ(one.nodePosition(f, i), two.nodePosition(f, i)) << f << " " << i;
        }
    }
}

// The exact path is the oracle: every shipped scene, culled at 1 mm/s, moves its fibers within
// 10 % of their largest motion of the exact run (anchored tentacles, guided plants, contacts
// and all). Scenes in paper units (Phi ~ 1e4) reach everything at that cut-off and match exactly.
TEST(Culling, EveryShippedSceneStaysCloseToTheExactRun) {
    for (const auto& entry : std::filesystem::directory_iterator(ANEMONE_SOURCE_DIR "/scenes")) {
        if (entry.path().extension() != ".toml") continue;
        SceneLoadResult loaded = loadSceneFile(entry.path());
        ASSERT_TRUE(loaded.scene) << entry.path();
        WorldDesc culledDesc = loaded.scene->world;
        culledDesc.settings.solver.cullSpeed = 1e-3;
        World exact(loaded.scene->world), culled(culledDesc);
        for (int k = 0; k < 20; ++k) {
            exact.step();
            culled.step();
        }
        double moved = 0.0, difference = 0.0;
        for (FiberId f = 0; f < exact.fiberCount(); ++f) {
            for (int i = 0; i < exact.nodeCount(f); ++i) {
                const Vec3 p = exact.nodePosition(f, i);
                moved =
                    std::max(moved, glm::length(p - exact.fiberDesc(f).restNodes[std::size_t(i)]));
                difference = std::max(difference, glm::length(p - culled.nodePosition(f, i)));
            }
        }
        EXPECT_LE(difference, 0.1 * moved) << entry.path().filename() << ": moved " << moved;
    }
}

}  // namespace
}  // namespace anemone
