// The skin: rings orthogonal to their segments with the node's radius, twist-free frames, closed
// tubes, documented counts.
#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <map>

#include "test_scenes.hpp"

namespace anemone::skin {
namespace {

// A strongly curved fiber: the figure-12 fiber swept round a whirlwind.
World curvedWorld(FiberLook::Skin skinKind) {
    WorldDesc desc = test::paperDensity();
    FiberDesc f = test::figure12Fiber({0, 0, 0}, 1e4);
    f.look.skin = skinKind;
    desc.fibers.push_back(f);
    Singularity w = test::local(SingularityKind::Whirlwind, {30, 0, 60}, 1e4, 10);
    desc.field.singularities.push_back(w);
    World world(desc);
    for (int k = 0; k < 60; ++k) world.step();
    return world;
}

TEST(Skin, RingsAreOrthogonalToTheirSegmentsWithTheNodesRadius) {
    World world = curvedWorld(FiberLook::Skin::Tube);
    SkinBuilder builder(world);
    const Mesh mesh = builder.build(world);
    const int R = 8, n = 22;
    double turning = 0.0;
    for (int i = 0; i < n; ++i) {
        const std::size_t s = static_cast<std::size_t>(std::max(i, 1));
        const Vec3 t = glm::normalize(world.nodePosition(0, static_cast<int>(s)) -
                                      world.nodePosition(0, static_cast<int>(s) - 1));
        if (i >= 2) {
            const Vec3 previous =
                glm::normalize(world.nodePosition(0, i - 1) - world.nodePosition(0, i - 2));
            turning += std::acos(std::clamp(glm::dot(t, previous), -1.0, 1.0));
        }
        const Vec3 p = world.nodePosition(0, i);
        const double r = world.fiberDesc(0).radii[static_cast<std::size_t>(i)];
        for (int k = 0; k < R; ++k) {
            const Vec3 v = Vec3(mesh.positions[static_cast<std::size_t>(i * R + k)]);
            EXPECT_NEAR(glm::dot(v - p, t) / r, 0.0, 1e-5) << "ring " << i;
            EXPECT_NEAR(glm::length(v - p) / r, 1.0, 1e-5) << "ring " << i;
            const Vec3 normal = Vec3(mesh.normals[static_cast<std::size_t>(i * R + k)]);
            EXPECT_NEAR(glm::length(normal), 1.0, 1e-6);
            EXPECT_GT(glm::dot(normal, glm::normalize(v - p)), 0.9);  // outward
        }
    }
    EXPECT_GT(turning, 1.5);  // the fiber really is strongly curved (radians of turning)
}

TEST(Skin, FramesAreContinuousAlongAStronglyCurvedFiber) {
    World world = curvedWorld(FiberLook::Skin::Tube);
    const Mesh mesh = SkinBuilder(world).build(world);
    const int R = 8;
    for (int i = 1; i < 22; ++i) {
        // Vertex k of consecutive rings points the same way, give or take the bend: no flip, no
        // twist by a vertex or more.
        for (int k = 0; k < R; ++k) {
            const Vec3 a = Vec3(mesh.normals[static_cast<std::size_t>((i - 1) * R + k)]);
            const Vec3 b = Vec3(mesh.normals[static_cast<std::size_t>(i * R + k)]);
            EXPECT_GT(glm::dot(a, b), 0.7) << "ring " << i << " vertex " << k;
        }
    }
}

// Edges used by one triangle only: the mesh's open boundary.
std::size_t boundaryEdges(const Mesh& mesh) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        for (int e = 0; e < 3; ++e) {
            std::uint32_t a = mesh.indices[t + e], b = mesh.indices[t + (e + 1) % 3];
            if (a > b) std::swap(a, b);
            ++uses[{a, b}];
        }
    }
    std::size_t open = 0;
    for (const auto& [edge, count] : uses) {
        EXPECT_LE(count, 2);
        open += count == 1;
    }
    return open;
}

TEST(Skin, TubesAndColumnsAreClosedExceptAtTheRoot) {
    for (FiberLook::Skin kind : {FiberLook::Skin::Tube, FiberLook::Skin::Column}) {
        World world = curvedWorld(kind);
        const Mesh mesh = SkinBuilder(world).build(world);
        // the root ring only: 8 vertices around a tube, four times as many around a column
        EXPECT_EQ(boundaryEdges(mesh), std::size_t(ringVerticesOf(kind, 8)));
        const SkinCounts c = skinCounts(kind, 22, 8);
        EXPECT_EQ(mesh.positions.size(), c.vertices);
        EXPECT_EQ(mesh.indices.size(), 3u * c.triangles);
        for (std::uint32_t i : mesh.indices) EXPECT_LT(i, mesh.positions.size());
    }
}

TEST(Skin, RibbonsAreAsWideAsTwiceTheRadius) {
    World world = curvedWorld(FiberLook::Skin::Ribbon);
    const Mesh mesh = SkinBuilder(world).build(world);
    ASSERT_EQ(mesh.positions.size(), 44u);
    for (int i = 0; i < 22; ++i) {
        const Vec3 a = Vec3(mesh.positions[2 * static_cast<std::size_t>(i)]);
        const Vec3 b = Vec3(mesh.positions[2 * static_cast<std::size_t>(i) + 1]);
        EXPECT_NEAR(glm::length(b - a), 2.0 * world.fiberDesc(0).radii[static_cast<std::size_t>(i)],
                    1e-4);
        EXPECT_NEAR(glm::length(0.5 * (a + b) - world.nodePosition(0, i)), 0.0, 1e-4);
    }
}

TEST(Skin, ThePaperScenesTentaclesHave126720Vertices) {
    const SceneLoadResult r =
        loadSceneFile(std::string(ANEMONE_SOURCE_DIR) + "/scenes/paper-performance.toml");
    ASSERT_TRUE(r.scene);
    World world(r.scene->world);
    const Mesh mesh = SkinBuilder(world).build(world);
    std::size_t tentacleVertices = 0, tentacles = 0;
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        if (world.fiberDesc(f).look.skin == FiberLook::Skin::Tube) {
            tentacleVertices += mesh.fibers[f].vertexCount;
            ++tentacles;
        }
    }
    EXPECT_EQ(tentacles, 36u * 40u);
    EXPECT_EQ(tentacleVertices, 126720u);  // 11 rings of 8 per tentacle, as the paper counts
    // The mesh follows the skeleton as it moves.
    const glm::vec3 before = mesh.positions[mesh.fibers[1].firstVertex + 9 * 8];
    Mesh moving = mesh;
    SkinBuilder builder(world);
    for (int k = 0; k < 20; ++k) world.step();
    builder.update(world, moving);
    EXPECT_GT(glm::length(moving.positions[mesh.fibers[1].firstVertex + 9 * 8] - before), 1e-4f);
}

// The glTF export binds every vertex rigidly to its node's skin frame: moving the rest vertices
// by each frame's motion must give the skin the builder makes for the bent shape, for all three
// kinds of skin.
TEST(Skin, EveryVertexMovesRigidlyWithItsNodesFrame) {
    WorldDesc desc;
    for (FiberLook::Skin kind :
         {FiberLook::Skin::Tube, FiberLook::Skin::Column, FiberLook::Skin::Ribbon}) {
        FiberDesc f = test::figure12Fiber({double(desc.fibers.size()) * 30.0, 0, 0});
        f.look.skin = kind;
        desc.fibers.push_back(f);
    }
    desc.field.singularities.push_back(
        test::local(SingularityKind::Whirlwind, {20, 10, 80}, 20000.0, 10.0));
    World world(desc);
    SkinBuilder builder(world);
    const Mesh rest = builder.build(world);
    std::vector<std::vector<SkinFrame>> restFrames(world.fiberCount());
    for (FiberId f = 0; f < world.fiberCount(); ++f) skinFrames(world, f, restFrames[f]);
    for (int k = 0; k < 100; ++k) world.step();
    Mesh bent = rest;
    builder.update(world, bent);
    const auto matrix = [](const SkinFrame& s) {
        glm::dmat4 m(glm::dmat3(s.normal, s.binormal, s.tangent));
        m[3] = glm::dvec4(s.position, 1.0);
        return m;
    };
    std::vector<SkinFrame> now;
    double worst = 0.0, moved = 0.0;
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        skinFrames(world, f, now);
        const Mesh::Range& range = rest.fibers[f];
        for (std::uint32_t v = 0; v < range.vertexCount; ++v) {
            const int node =
                vertexNode(world.fiberDesc(f).look.skin, world.nodeCount(f), 8, int(v));
            const glm::dmat4 motion = matrix(now[std::size_t(node)]) *
                                      glm::inverse(matrix(restFrames[f][std::size_t(node)]));
            const Vec3 p =
                Vec3(motion * glm::dvec4(Vec3(rest.positions[range.firstVertex + v]), 1.0));
            worst = std::max(worst, glm::length(p - Vec3(bent.positions[range.firstVertex + v])));
            moved = std::max(moved, glm::length(Vec3(bent.positions[range.firstVertex + v] -
                                                     rest.positions[range.firstVertex + v])));
        }
    }
    EXPECT_GT(moved, 20.0);  // the fibers did bend
    EXPECT_LT(worst, 1e-4);  // float32 vertices of a 105-long fiber
}

TEST(Skin, VertexColoursFollowTheLook) {
    FiberDesc f = test::figure12Fiber();
    f.look.baseColour = {1.0f, 0.0f, 0.0f};
    f.look.tipColour = {0.0f, 0.0f, 1.0f};
    f.look.stripes = 4;
    f.look.stripeColour = {0.0f, 1.0f, 0.0f};
    World world;
    world.addFiber(f);
    SkinBuilder builder(world);
    const Mesh mesh = builder.build(world);
    const std::vector<glm::vec3> colours = vertexColours(world, mesh);
    ASSERT_EQ(colours.size(), mesh.positions.size());
    EXPECT_EQ(colours.front(), glm::vec3(1, 0, 0));  // the root ring: base
    EXPECT_EQ(colours.back(), glm::vec3(0, 0, 1));   // the tip's dome: tip
    int striped = 0;
    for (const glm::vec3& c : colours) striped += c.y > 0.99f ? 1 : 0;
    EXPECT_GT(striped, 8 * 4);  // a ring or more in each of the 4 bands
}

}  // namespace
}  // namespace anemone::skin
