// The water at the seabed (docs/flow.md): no flow into the floor or the rocks, the closed forms
// it is built from (images in a plane floor, the sphere in a uniform stream), the log law, and
// every shipped scene with terrain, checked at thousands of points against normals taken here by
// finite differences of the surfaces themselves.
#include <anemone/field.hpp>
#include <anemone/marine_snow.hpp>
#include <anemone/scene.hpp>
#include <anemone/world.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>

#include "field/field_kernels.hpp"
#include "field/seabed.hpp"

namespace anemone {
namespace {

Terrain flatTerrain(double height) {
    Terrain t;
    t.origin = {-2, -2};
    t.cellSize = 0.1;
    t.countX = t.countY = 41;
    t.heights.assign(41 * 41, height);
    return t;
}

Seabed seabedWith(Obstacles obstacles, BoundaryLayer layer = BoundaryLayer::None) {
    Seabed seabed;
    seabed.obstacles = std::make_shared<const Obstacles>(std::move(obstacles));
    seabed.settings.boundaryLayer = layer;
    return seabed;
}

Singularity current(Vec3 direction, double speed) {
    Singularity s;
    s.kind = SingularityKind::Directional;
    s.axis.set(direction);
    s.phi.set(speed);
    return s;
}

Singularity local(SingularityKind kind, Vec3 center, double phi, Vec3 axis = {0, 0, 1}) {
    Singularity s;
    s.kind = kind;
    s.center.set(center);
    s.phi.set(phi);
    s.phiMax.set(2.0);
    s.axis.set(axis);
    return s;
}

// The floor's upward normal at (x, y) by central differences of its height alone.
Vec3 floorNormalByDifferences(const Terrain& t, double x, double y) {
    constexpr double h = 1e-6;
    const double dx =
        (detail::smoothFloorAt(t, x + h, y).height - detail::smoothFloorAt(t, x - h, y).height) /
        (2 * h);
    const double dy =
        (detail::smoothFloorAt(t, x, y + h).height - detail::smoothFloorAt(t, x, y - h).height) /
        (2 * h);
    return glm::normalize(Vec3{-dx, -dy, 1.0});
}

// A rock's outward normal at p by central differences of |p - c| - R((p - c) / |p - c|).
Vec3 rockNormalByDifferences(const Rock& rock, Vec3 p, double h = 1e-6) {
    const auto f = [&](Vec3 q) {
        const Vec3 d = q - rock.center;
        return glm::length(d) - rock.surfaceRadius(glm::normalize(d));
    };
    Vec3 g;
    for (int k = 0; k < 3; ++k) {
        Vec3 e{0, 0, 0};
        e[k] = h;
        g[k] = (f(p + e) - f(p - e)) / (2 * h);
    }
    return glm::normalize(g);
}

// The same scene in the paper's open sea: no walls and no boundary layer.
WorldDesc inTheOpenSea(WorldDesc desc) {
    desc.settings.seabed.flow = SeabedFlow::Open;
    desc.settings.seabed.boundaryLayer = BoundaryLayer::None;
    desc.settings.canopy.shelter = CanopyShelter::None;
    return desc;
}

TEST(Seabed, ASourceAboveAFlatFloorIsItsOwnFieldPlusItsMirrorImage) {
    FlowField field;
    field.singularities.push_back(local(SingularityKind::Source, {0.1, -0.2, 0.3}, 0.02));
    field.seabed = seabedWith(Obstacles{flatTerrain(-0.1), {}});
    const FieldSnapshot snapshot = field.snapshot(0.0);
    std::mt19937 random(3);
    std::uniform_real_distribution<double> across(-1.0, 1.0), up(0.0, 1.0);
    for (int i = 0; i < 500; ++i) {
        // Above the wall layer the field is the closed form: the source and its image at z' =
        // 2 h - z, with the same Phi.
        const Vec3 p{across(random), across(random), -0.1 + 0.05 + up(random)};
        const Vec3 expected = sourceVelocity(p, {0.1, -0.2, 0.3}, 0.02, 2.0) +
                              sourceVelocity(p, {0.1, -0.2, -0.5}, 0.02, 2.0);
        const Vec3 got = sampleVelocity(snapshot, p);
        EXPECT_LT(glm::length(got - expected), 1e-14 * (1.0 + glm::length(expected))) << i;
        // On the floor, no normal flow: the two normal components cancel.
        const Vec3 floor{p.x, p.y, -0.1};
        const Vec3 v = sampleVelocity(snapshot, floor);
        EXPECT_LT(std::abs(v.z), 1e-15) << i;
        EXPECT_GT(glm::length(v), 0.0);
    }
}

TEST(Seabed, AWhirlwindNearAFlatFloorHasAnImageTurningTheOtherWay) {
    // A vortex with its axis along the floor (y) at height 0.2: its image at -0.2 turns the
    // other way, so that between them, at the floor, the flows along x add and the vertical ones
    // cancel.
    FlowField field;
    field.singularities.push_back(local(SingularityKind::Whirlwind, {0, 0, 0.2}, 0.01, {0, 1, 0}));
    field.seabed = seabedWith(Obstacles{flatTerrain(0.0), {}});
    const FieldSnapshot snapshot = field.snapshot(0.0);
    for (double x = -1.0; x <= 1.0; x += 0.01) {
        const Vec3 p{x, 0.3, 0.0};
        const Vec3 v = sampleVelocity(snapshot, p);
        EXPECT_LT(std::abs(v.z), 1e-15) << x;
        const Vec3 single = whirlwindVelocity(p, {0, 0, 0.2}, {0, 1, 0}, 0.01, 2.0);
        EXPECT_NEAR(v.x, 2.0 * single.x, 1e-15) << x;
        const Vec3 above{x, 0.3, 0.6};
        const Vec3 expected = whirlwindVelocity(above, {0, 0, 0.2}, {0, 1, 0}, 0.01, 2.0) +
                              whirlwindVelocity(above, {0, 0, -0.2}, {0, -1, 0}, 0.01, 2.0);
        EXPECT_LT(glm::length(sampleVelocity(snapshot, above) - expected), 1e-15) << x;
    }
}

TEST(Seabed, AUniformStreamPastASphereIsThePotentialFlowSolution) {
    constexpr double a = 0.3, speed = 0.2;
    const Vec3 c{0.5, -0.2, 0.4}, u{speed, 0, 0};
    FlowField field;
    field.singularities.push_back(current({1, 0, 0}, speed));
    Rock sphere;
    sphere.center = c;
    sphere.radius = a;
    sphere.roughness = 0.0;
    field.seabed = seabedWith(Obstacles{std::nullopt, {sphere}});
    const FieldSnapshot snapshot = field.snapshot(0.0);
    std::mt19937 random(5);
    std::normal_distribution<double> gauss;
    for (int i = 0; i < 2000; ++i) {
        const Vec3 direction = glm::normalize(Vec3{gauss(random), gauss(random), gauss(random)});
        // On the surface: tangent, with speed 3/2 U sin(theta).
        const Vec3 v = sampleVelocity(snapshot, c + a * direction);
        const double sinTheta = std::sqrt(std::max(0.0, 1.0 - direction.x * direction.x));
        EXPECT_LT(std::abs(glm::dot(v, direction)), 1e-12 * speed) << i;
        EXPECT_NEAR(glm::length(v), 1.5 * speed * sinTheta, 1e-12 * speed) << i;
        // Beyond the wall layer, the whole field: grad (U . x (1 + a^3 / (2 r^3))).
        const double r = a + 0.05 + 2.0 * std::abs(gauss(random)) * a;
        const Vec3 x = r * direction;
        const Vec3 expected =
            u +
            0.5 * a * a * a * (u / (r * r * r) - 3.0 * glm::dot(u, x) * x / (r * r * r * r * r));
        EXPECT_LT(glm::length(sampleVelocity(snapshot, c + x) - expected), 1e-14) << i;
    }
}

TEST(Seabed, TheLogLawHoldsInTheLowerHalfAndMeetsTheFreeStreamSmoothly) {
    constexpr double z0 = 0.002, delta = 0.4, speed = 0.3, kappa = 0.41;
    FlowField field;
    field.singularities.push_back(current({1, 0, 0}, speed));
    field.seabed = seabedWith(Obstacles{flatTerrain(0.0), {}}, BoundaryLayer::Log);
    field.seabed.settings.roughness = z0;
    field.seabed.settings.layerHeight = delta;
    const FieldSnapshot snapshot = field.snapshot(0.0);
    const double frictionVelocity = kappa * speed / std::log1p(delta / z0);
    double previous = 0.0;
    for (double z = 0.001; z < 0.8; z += 0.001) {
        const double u = sampleVelocity(snapshot, {0.2, 0.1, z}).x;
        EXPECT_GE(u, previous) << z;  // monotone up to the free stream
        previous = u;
        if (z <= 0.5 * delta) {
            EXPECT_NEAR(u, frictionVelocity / kappa * std::log1p(z / z0), 1e-14) << z;
            // The log law itself, (u*/kappa) ln(z/z0), to within the z0/z the ln(1 + .) adds.
            if (z > 20 * z0) {
                EXPECT_NEAR(u, frictionVelocity / kappa * std::log(z / z0),
                            frictionVelocity / kappa * z0 / z)
                    << z;
            }
        }
        if (z >= delta) {
            EXPECT_EQ(u, speed) << z;
        }
    }
    // No kink where the blend starts and ends: one-sided slopes agree.
    for (const double at : {0.5 * delta, delta}) {
        const auto uAt = [&](double z) { return sampleVelocity(snapshot, {0.2, 0.1, z}).x; };
        constexpr double h = 1e-6;
        const double below = (uAt(at) - uAt(at - h)) / h, above = (uAt(at + h) - uAt(at)) / h;
        EXPECT_NEAR(below, above, 1e-3 * std::abs(below) + 1e-6) << at;
    }
    EXPECT_EQ(sampleVelocity(snapshot, {0.2, 0.1, 0.0}).x, 0.0);
}

// Every shipped scene with terrain or rocks, solid, with the layer and without: no normal flow at
// points on the floor (away from the rocks) and on the rocks (above the floor's wall layer).
TEST(Seabed, NoFlowIntoTheFloorOrTheRocksOfAnyShippedScene) {
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(ANEMONE_SOURCE_DIR "/scenes")) {
        if (entry.path().extension() != ".toml") continue;
        SceneLoadResult loaded = loadSceneFile(entry.path());
        ASSERT_TRUE(loaded.scene) << entry.path();
        WorldDesc& desc = loaded.scene->world;
        if (desc.obstacles.empty()) continue;
        ++scenes;
        for (const BoundaryLayer layer : {BoundaryLayer::Log, BoundaryLayer::None}) {
            desc.settings.seabed.boundaryLayer = layer;
            const World world(desc);
            const FlowField& field = world.field();
            const Obstacles& obstacles = world.obstacles();
            const double wall = field.seabed.settings.wallLayer;
            std::mt19937 random(11);
            for (const double time : {0.0, 1.3, 4.1}) {
                const FieldSnapshot snapshot = field.snapshot(time);
                double freeStream = 0.0, worst = 0.0, worstOnRocks = 0.0;
                int floorPoints = 0, rockPoints = 0;
                const auto nearARock = [&](Vec3 p) {
                    for (const Rock& rock : obstacles.rocks) {
                        if (detail::rockSurfaceNear(rock, p).gap < wall) return true;
                    }
                    return false;
                };
                if (obstacles.terrain) {
                    const Terrain& t = *obstacles.terrain;
                    std::uniform_real_distribution<double> x(
                        t.origin.x, t.origin.x + (t.countX - 1) * t.cellSize);
                    std::uniform_real_distribution<double> y(
                        t.origin.y, t.origin.y + (t.countY - 1) * t.cellSize);
                    while (floorPoints < 2000) {
                        const double px = x(random), py = y(random);
                        const Vec3 p{px, py, detail::smoothFloorAt(t, px, py).height};
                        if (nearARock(p)) continue;
                        ++floorPoints;
                        const Vec3 v = sampleVelocity(snapshot, p);
                        worst = std::max(
                            worst, std::abs(glm::dot(v, floorNormalByDifferences(t, px, py))));
                        freeStream = std::max(
                            freeStream, glm::length(sampleVelocity(snapshot, p + Vec3{0, 0, 1.0})));
                    }
                }
                std::normal_distribution<double> gauss;
                for (const Rock& rock : obstacles.rocks) {
                    for (int k = 0; k < 1000; ++k) {
                        const Vec3 u =
                            glm::normalize(Vec3{gauss(random), gauss(random), gauss(random)});
                        const Vec3 p = rock.center + rock.surfaceRadius(u) * u;
                        if (obstacles.terrain) {
                            const double floor =
                                detail::smoothFloorAt(*obstacles.terrain, p.x, p.y).height;
                            if (p.z - floor < 2 * wall)
                                continue;  // under the sand or in the crease
                        }
                        ++rockPoints;
                        const Vec3 v = sampleVelocity(snapshot, p);
                        worstOnRocks = std::max(
                            worstOnRocks, std::abs(glm::dot(v, rockNormalByDifferences(rock, p))));
                        freeStream = std::max(freeStream, glm::length(v));
                    }
                }
                std::printf(
                    "%s t = %.1f layer %s: %d floor points, %d rock points; largest "
                    "normal flow / free stream: floor %.2g, rocks %.2g\n",
                    entry.path().filename().c_str(), time, nameOf(layer).data(), floorPoints,
                    rockPoints, worst / freeStream, worstOnRocks / freeStream);
                EXPECT_GT(freeStream, 1e-3) << entry.path();
                EXPECT_GE(floorPoints + rockPoints, 2000) << entry.path();
                EXPECT_LT(worst, 1e-9 * freeStream)
                    << entry.path() << " floor, t = " << time << " layer " << nameOf(layer);
                // The check's own normal, by differences of glm::perlin, holds to about 3e-9 (its
                // change from a step of 1e-6 to one of 3e-6), so it can show no less than that.
                EXPECT_LT(worstOnRocks, 1e-8 * freeStream)
                    << entry.path() << " rocks, t = " << time << " layer " << nameOf(layer);
            }
        }
    }
    EXPECT_GE(scenes, 3);
}

TEST(Seabed, ARoughnessNotBelowTheLayersHeightIsRefused) {
    WorldSettings settings;
    EXPECT_EQ(settingsConflict(settings), "");
    settings.seabed.roughness = 0.5;
    settings.seabed.layerHeight = 0.5;
    EXPECT_NE(settingsConflict(settings).find("not below the boundary layer's height"),
              std::string::npos);
    EXPECT_THROW(World{settings}, std::invalid_argument);
}

TEST(Seabed, TheCostModelPricesTheFloorsPassItsImagesAndTheRocksDoublets) {
    SceneLoadResult loaded = loadSceneFile(ANEMONE_SOURCE_DIR "/scenes/reef.toml");
    ASSERT_TRUE(loaded.scene);
    WorldDesc solid = loaded.scene->world;
    const WorldDesc open = inTheOpenSea(solid);
    // The reef: 3 local singularities (3 images), 3 rocks.
    EXPECT_DOUBLE_EQ(estimateCost(solid).fieldEvaluation - estimateCost(open).fieldEvaluation,
                     kSeabedPassCost + 6 * kFieldCostPerSingularity);
    // A thousand rocks cost a thousand doublets at every node.
    for (int i = 0; i < 1000; ++i) solid.obstacles.rocks.push_back(Rock{});
    EXPECT_NEAR(estimateCost(solid).fieldEvaluation - estimateCost(open).fieldEvaluation,
                kSeabedPassCost + 1006 * kFieldCostPerSingularity, 1e-9);
}

TEST(Seabed, TheOpenSeaIsThePapersFieldBitForBit) {
    SceneLoadResult loaded = loadSceneFile(ANEMONE_SOURCE_DIR "/scenes/reef.toml");
    ASSERT_TRUE(loaded.scene);
    WorldDesc solid = loaded.scene->world;
    const WorldDesc open = inTheOpenSea(solid);
    WorldDesc none = solid;
    none.obstacles = {};
    const FieldSnapshot a = World(open).field().snapshot(2.0),
                        b = World(none).field().snapshot(2.0),
                        c = World(solid).field().snapshot(2.0);
    int differ = 0;
    for (double x = -1.0; x <= 1.0; x += 0.1) {
        for (double z = -0.1; z <= 0.6; z += 0.05) {
            const Vec3 p{x, 0.3 * x, z};
            EXPECT_EQ(sampleVelocity(a, p), sampleVelocity(b, p));
            differ += sampleVelocity(c, p) != sampleVelocity(a, p);
        }
    }
    EXPECT_GT(differ, 100);
}

TEST(Seabed, CulledAndSinglePrecisionSamplesSeeTheSameWater) {
    SceneLoadResult loaded = loadSceneFile(ANEMONE_SOURCE_DIR "/scenes/reef.toml");
    ASSERT_TRUE(loaded.scene);
    const FlowField& field = loaded.scene->world.field;
    ASSERT_TRUE(field.seabed.shapesTheFlow());
    const FieldSnapshot snapshot = field.snapshot(1.0);
    for (double x = -1.0; x <= 1.0; x += 0.05) {
        const Vec3 p{x, 0.45 + 0.1 * x, 0.02};
        const Vec3 exact = sampleVelocity(snapshot, p);
        // Culling windows each singularity (images included); the seabed is applied after.
        EXPECT_LT(glm::length(sampleVelocity(snapshot, p, 1e-4) - exact),
                  1e-2 * glm::length(exact) + 4e-3);
        float px = float(p.x), py = float(p.y), pz = float(p.z), vx, vy, vz;
        detail::sampleLanes<1>(snapshot.data(), &px, &py, &pz, &vx, &vy, &vz);
        EXPECT_LT(glm::length(Vec3{vx, vy, vz} - exact), 1e-5 * (glm::length(exact) + 1e-3)) << x;
    }
}

TEST(Seabed, MarineSnowSlidesRoundARockInsteadOfThroughIt) {
    // Specks in a periodic box round a sphere, carried 12 s by a 0.1 m/s current: in the open sea
    // those in its path drift through it; with the solid seabed none that starts outside it gets
    // into it.
    Rock sphere;
    sphere.center = {0, 0, 0};
    sphere.radius = 0.2;
    sphere.roughness = 0.0;
    WorldDesc desc;
    desc.field.singularities.push_back(current({1, 0, 0}, 0.1));
    desc.obstacles.rocks.push_back(sphere);
    MarineSnowSettings slab;
    slab.count = 3000;
    slab.boxMin = {-0.7, -0.5, -0.5};
    slab.boxMax = {0.7, 0.5, 0.5};
    for (const SeabedFlow flow : {SeabedFlow::Open, SeabedFlow::Solid}) {
        desc.settings.seabed.flow = flow;
        const World world(desc);
        MarineSnow snow(slab);
        std::vector<bool> outside(slab.count), entered(slab.count, false);
        for (std::size_t i = 0; i < slab.count; ++i)
            outside[i] = glm::length(snow.positions()[i]) > 0.2;
        for (int frame = 1; frame <= 240; ++frame) {
            snow.advanceTo(world.field(), 0.05 * frame);
            const auto specks = snow.positions();
            for (std::size_t i = 0; i < specks.size(); ++i) {
                if (outside[i] && glm::length(specks[i]) < 0.2 - 1e-3) entered[i] = true;
            }
        }
        const auto inside = std::count(entered.begin(), entered.end(), true);
        if (flow == SeabedFlow::Open) {
            EXPECT_GT(inside, 200);
        } else {
            EXPECT_EQ(inside, 0);
        }
    }
}

}  // namespace
}  // namespace anemone
