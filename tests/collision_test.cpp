// Collisions: fiber nodes never end up inside a rock or the terrain, and lengths stay exact.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_scenes.hpp"

namespace anemone {
namespace {

WorldDesc fibersBesideARock(bool withRock) {
    WorldDesc desc;
    builders::FiberGrid grid;
    grid.countX = 3;
    grid.countY = 3;
    grid.spacingX = grid.spacingY = 0.05;
    grid.nodeCount = 12;
    grid.segmentLength = 0.03;
    grid.radii = linearRadii(12, 0.004, 0.002);
    grid.stiffness = 2e5;
    builders::addFiberGrid(desc, grid);
    if (withRock) desc.obstacles.rocks.push_back(Rock{{0.2, 0, 0.06}, 0.1, 0.25, 1.5, 7});
    desc.field.singularities.push_back(
        test::current({1, 0, 0}, 0.3));  // lays them flat without the rock
    return desc;
}

TEST(Collision, AStrongCurrentCannotPushNodesIntoARock) {
    for (SolverMode mode : {SolverMode::Paper, SolverMode::Dynamic}) {
        WorldDesc freeDesc = fibersBesideARock(false), blockedDesc = fibersBesideARock(true);
        freeDesc.settings.solver.mode = blockedDesc.settings.solver.mode = mode;
        World free(freeDesc), blocked(blockedDesc);
        for (int k = 0; k < 100; ++k) {
            free.step();
            blocked.step();
        }
        const Obstacles& obstacles = blocked.obstacles();
        int insideWithoutTheRock = 0, touching = 0;
        Vec3 outward;
        for (FiberId f = 0; f < blocked.fiberCount(); ++f) {
            for (int i = 1; i < blocked.nodeCount(f); ++i) {
                EXPECT_GE(obstacles.signedDistance(blocked.nodePosition(f, i), outward), 0.0)
                    << f << " " << i << " mode " << int(mode);
                insideWithoutTheRock +=
                    obstacles.signedDistance(free.nodePosition(f, i), outward) < 0.0;
                touching += obstacles.signedDistance(blocked.nodePosition(f, i), outward) < 1e-3;
            }
        }
        EXPECT_GT(insideWithoutTheRock, 10);  // the rock really is in the way
        EXPECT_GT(touching, 5);               // and the fibers rest against it
        EXPECT_LT(blocked.maxSegmentLengthError(), 1e-12);
    }
}

TEST(Collision, NodesStayAboveAPerlinTerrainInBothModes) {
    for (SolverMode mode : {SolverMode::Paper, SolverMode::Dynamic}) {
        WorldDesc desc;
        desc.settings.solver.mode = mode;
        TerrainParams tp;
        tp.sizeX = tp.sizeY = 1.0;
        tp.amplitude = 0.05;
        tp.wavelength = 0.5;
        desc.obstacles.terrain = makePerlinTerrain(tp);
        for (int k = 0; k < 20; ++k) {
            const double x = -0.4 + 0.04 * k, y = 0.02 * (k % 5);
            FiberDesc f;
            f.restNodes =
                straightNodes({x, y, desc.obstacles.terrain->heightAt(x, y)}, {0, 0, 1}, 10, 0.02);
            f.radii = linearRadii(10, 0.003, 0.0015);
            f.stiffness = 1e5;
            desc.fibers.push_back(f);
        }
        desc.field.singularities.push_back(
            test::current({1, 0.3, -1.0}, 0.6));  // pushes down and along
        World world(desc);
        for (int k = 0; k < 80; ++k) world.step();
        const Terrain& terrain = *world.obstacles().terrain;
        int low = 0;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            for (int i = 1; i < world.nodeCount(f); ++i) {
                const Vec3 p = world.nodePosition(f, i);
                EXPECT_GE(p.z, terrain.heightAt(p.x, p.y) - 1e-9) << f << " " << i;
                low += p.z - terrain.heightAt(p.x, p.y) < 0.01;
            }
        }
        EXPECT_GT(low, 20);  // pressed onto the ground
        EXPECT_LT(world.maxSegmentLengthError(), 1e-12);
        for (const Vec3& p : test::allPositions(world)) EXPECT_TRUE(std::isfinite(p.x + p.y + p.z));
    }
}

TEST(Collision, PerlinTerrainAndRocksAreDeterministicAndVaried) {
    TerrainParams tp;
    const Terrain a = makePerlinTerrain(tp), b = makePerlinTerrain(tp);
    EXPECT_EQ(a.heights, b.heights);
    tp.seed = 2;
    EXPECT_NE(makePerlinTerrain(tp).heights, a.heights);
    const auto [lo, hi] = std::minmax_element(a.heights.begin(), a.heights.end());
    EXPECT_GT(*hi - *lo, 0.05);  // not flat
    const Rock rock{{0, 0, 0}, 1.0, 0.3, 1.5, 3};
    double smallest = 10, largest = 0;
    for (int k = 0; k < 200; ++k) {
        const double t = 0.1 * k, u = 0.37 * k;
        const Vec3 d =
            glm::normalize(Vec3{std::cos(t) * std::sin(u), std::sin(t) * std::sin(u), std::cos(u)});
        const double r = rock.surfaceRadius(d);
        smallest = std::min(smallest, r);
        largest = std::max(largest, r);
    }
    EXPECT_GT(largest - smallest, 0.1);
    EXPECT_GE(smallest, 0.7 - 1e-12);
    EXPECT_LE(largest, 1.3 + 1e-12);
}

// The height is read from the grid's cells: a NaN or infinite coordinate must still read a cell
// (std::clamp passes a NaN through and its cast to int is undefined; the sweep crashed there once).
TEST(Collision, TerrainHeightAtANonFiniteCoordinateReadsAnEdgeCell) {
    const Terrain t = makePerlinTerrain(TerrainParams{});
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(t.heightAt(nan, nan), t.heights.front());
    EXPECT_EQ(t.heightAt(-inf, -inf), t.heights.front());
    EXPECT_EQ(t.heightAt(inf, inf), t.heights.back());
    EXPECT_TRUE(std::isfinite(t.heightAt(nan, 0.0)));
}

}  // namespace
}  // namespace anemone
