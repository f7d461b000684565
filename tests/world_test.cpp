// The World API: rotation invariance, determinism across thread counts, frames, host control.
#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

#include <bit>
#include <cstring>

#include "test_scenes.hpp"

namespace anemone {
namespace {

// FNV-1a over the bits of every position.
std::uint64_t hashPositions(const World& world) {
    std::uint64_t h = 1469598103934665603ull;
    for (const Vec3& p : test::allPositions(world)) {
        for (double c : {p.x, p.y, p.z}) {
            const auto bits = std::bit_cast<std::uint64_t>(c);
            for (int b = 0; b < 8; ++b) {
                h ^= (bits >> (8 * b)) & 0xffu;
                h *= 1099511628211ull;
            }
        }
    }
    return h;
}

WorldDesc busyScene() {
    WorldDesc desc = builders::paperBenchmark();
    // Uneven block fill and several node counts.
    desc.fibers.resize(301);
    desc.fibers.push_back(test::figure12Fiber({0.3, 0.3, 0}, 1e9));
    return desc;
}

TEST(World, SameBitsWithOneTwoAndThreeThreads) {
    std::vector<std::uint64_t> hashes;
    for (int threads : {1, 2, 3}) {
        WorldDesc desc = busyScene();
        desc.settings.solver.threads = threads;
        World world(desc);
        for (int k = 0; k < 60; ++k) world.step();
        hashes.push_back(hashPositions(world));
    }
    EXPECT_EQ(hashes[0], hashes[1]);
    EXPECT_EQ(hashes[0], hashes[2]);
}

TEST(World, SameBitsOnEveryRun) {
    auto run = [] {
        World world(busyScene());
        for (int k = 0; k < 40; ++k) world.step();
        return hashPositions(world);
    };
    EXPECT_EQ(run(), run());
}

TEST(World, RotatingTheWholeSceneRotatesTheResult) {
    const glm::dquat q = glm::angleAxis(0.7, glm::normalize(Vec3{1, -2, 0.5}));
    auto build = [&](bool rotated) {
        const auto R = [&](Vec3 v) { return rotated ? q * v : v; };
        WorldDesc desc = test::paperDensity();
        FiberDesc f = test::figure12Fiber({0, 0, 0}, 5e4, 2.0);
        for (Vec3& p : f.restNodes) p = R(p);
        desc.fibers.push_back(f);
        FiberDesc g = test::figure12Fiber({30, -10, 0}, 8e4, 3.0);
        for (Vec3& p : g.restNodes) p = R(p);
        desc.fibers.push_back(g);
        desc.field.singularities.push_back(
            test::local(SingularityKind::Source, R({40, 0, 80}), 1e4, 10));
        Singularity w = test::local(SingularityKind::Whirlwind, R({-30, 20, 60}), 1e4, 10);
        w.axis = R({0.2, 0.1, 1.0});
        desc.field.singularities.push_back(w);
        Singularity flow = test::current(R({1, 0.5, 0}), 2.0);
        flow.waves.push_back(Wave{1.0, 80.0, 4.0, R({1, 0, 0}), 0.3});
        desc.field.singularities.push_back(flow);
        Carrier fish;
        fish.path =
            Track<Vec3>({{0.0, R({-100, 0, 90})}, {5.0, R({100, 10, 90})}}, Interpolation::Smooth);
        fish.up = R({0, 0, 1});
        desc.field.carriers.push_back(fish);
        Singularity hole = test::local(SingularityKind::Hole, Vec3{5, 0, 0}, 2e4, 10);
        hole.carrier = 0;
        desc.field.singularities.push_back(hole);
        return desc;
    };
    World plain(build(false)), turned(build(true));
    for (int k = 0; k < 80; ++k) {
        plain.step();
        turned.step();
    }
    const auto a = test::allPositions(plain), b = test::allPositions(turned);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_NEAR(glm::length(q * a[i] - b[i]), 0.0, 1e-9 * 110.0) << "node " << i;
    }
}

TEST(World, NodeFramesAreOrthonormalAndFollowTheSegments) {
    WorldDesc desc = test::paperDensity();
    desc.fibers.push_back(test::figure12Fiber({0, 0, 0}, 1e4));
    Singularity w = test::local(SingularityKind::Whirlwind, {30, 0, 60}, 1e4, 10);
    desc.field.singularities.push_back(w);
    World world(desc);
    for (int k = 0; k < 50; ++k) world.step();
    for (int i = 1; i < 22; ++i) {
        const NodeFrame f = world.nodeFrame(0, i);
        const Vec3 segment =
            glm::normalize(world.nodePosition(0, i) - world.nodePosition(0, i - 1));
        EXPECT_NEAR(glm::length(f.tangent - segment), 0.0, 1e-12);
        EXPECT_NEAR(glm::dot(f.tangent, f.normal), 0.0, 1e-12);
        EXPECT_NEAR(glm::length(f.normal), 1.0, 1e-12);
        EXPECT_NEAR(glm::length(glm::cross(f.tangent, f.normal) - f.binormal), 0.0, 1e-12);
        // Twist-free: consecutive normals stay close (no flip).
        EXPECT_GT(glm::dot(f.normal, world.nodeFrame(0, i - 1).normal), 0.5);
    }
}

TEST(World, HostDrivesASingularityEveryFrame) {
    WorldDesc desc = test::paperDensity();
    desc.fibers.push_back(test::figure12Fiber());
    desc.field.singularities.push_back(test::local(SingularityKind::Hole, {60, 0, 80}, 1e4, 10.0));
    World world(desc);
    for (int k = 0; k < 60; ++k) world.step();
    EXPECT_GT(world.nodePosition(0, 21).x, 10.0);
    world.field().singularities[0].center.set(
        Vec3{-60, 0, 80});  // the fish swims to the other side
    for (int k = 0; k < 60; ++k) world.step();
    EXPECT_LT(world.nodePosition(0, 21).x, -10.0);
}

TEST(World, BadFiberDescriptionsAreRejectedWithTheReason) {
    World world;
    FiberDesc f = test::figure12Fiber();
    f.radii[3] = -1.0;
    EXPECT_THROW(
        {
            try {
                world.addFiber(f);
            } catch (const std::invalid_argument& e) {
                EXPECT_NE(std::string(e.what()).find("radius 3"), std::string::npos);
                throw;
            }
        },
        std::invalid_argument);
    FiberDesc zero = test::figure12Fiber();
    zero.restNodes[5] = zero.restNodes[4];
    EXPECT_THROW(world.addFiber(zero), std::invalid_argument);
    EXPECT_THROW(world.step(-1.0), std::invalid_argument);
}

TEST(World, TimeAdvancesByTheStepAndTheDefaultIsFiftyMilliseconds) {
    World world;
    world.step();
    world.step(0.2);
    EXPECT_NEAR(world.time(), 0.25, 1e-15);
    EXPECT_EQ(world.settings().solver.timeStep, 0.05);
}

}  // namespace
}  // namespace anemone

namespace anemone {
namespace {

TEST(World, AnchoredRootsRideOnTheirParentNodeWhileItBends) {
    // docs/paper-map.md#anchoring: a wide foot and three tentacles rooted on its top; a current
    // bends the foot.
    WorldDesc desc;
    FiberDesc foot;
    foot.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, 6, 0.02);
    foot.radii.assign(6, 0.03);
    foot.stiffness = 2e4;
    desc.fibers.push_back(foot);
    const std::vector<Vec3> offsets = {{0.02, 0, 0}, {-0.01, 0.015, 0}, {0, -0.02, 0}};
    for (const Vec3& offset : offsets) {
        FiberDesc tentacle;
        tentacle.restNodes = straightNodes(foot.restNodes.back() + offset, {0, 0, 1}, 8, 0.005);
        tentacle.radii = linearRadii(8, 0.003, 0.001);
        tentacle.stiffness = 5e5;
        tentacle.anchorFiber = 0;  // on the top node
        desc.fibers.push_back(tentacle);
    }
    desc.field.singularities.push_back(test::current({1, 0, 0}, 0.3));
    World world(desc);
    for (int k = 0; k < 100; ++k) world.step();
    const Vec3 top = world.nodePosition(0, 5);
    EXPECT_GT(top.x, 0.01);  // the foot bent
    const NodeFrame frame = world.nodeFrame(0, 5);
    // The foot's frame at rest is (normal, binormal, tangent) = (x, y, z) for a vertical fiber.
    for (std::size_t k = 0; k < offsets.size(); ++k) {
        const Vec3 expected = top + offsets[k].x * frame.normal + offsets[k].y * frame.binormal +
                              offsets[k].z * frame.tangent;
        const Vec3 root = world.nodePosition(static_cast<FiberId>(k + 1), 0);
        EXPECT_NEAR(glm::length(root - expected), 0.0, 1e-12) << "tentacle " << k;
    }
    EXPECT_LT(world.maxSegmentLengthError(), 1e-12);
    // A tentacle's own bend is relative to the foot's top: with the foot tilted, a tentacle at rest
    // in its root frame points along the foot's top tangent.
    World still(desc);
    still.field().singularities.clear();
    still.setExternalForce(0, 5, {0.1, 0, 0});  // tilt the foot only
    for (int k = 0; k < 50; ++k) still.step();
    const Vec3 footTangent = still.nodeFrame(0, 5).tangent;
    const Vec3 tentacle = glm::normalize(still.nodePosition(1, 7) - still.nodePosition(1, 0));
    EXPECT_GT(glm::dot(footTangent, Vec3{0, 0, 1}), 0.0);
    EXPECT_LT(glm::dot(footTangent, Vec3{0, 0, 1}), 0.999);
    EXPECT_NEAR(glm::length(tentacle - footTangent), 0.0, 1e-9);
}

TEST(World, AnAnchorMustBeAddedFirst) {
    World world;
    FiberDesc f = test::figure12Fiber();
    f.anchorFiber = 3;
    EXPECT_THROW(world.addFiber(f), std::invalid_argument);
}

}  // namespace
}  // namespace anemone
