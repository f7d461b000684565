// Modelling: collision-based phyllotaxis, species presets, anemones and seagrass.
#include <anemone/model.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>

#include "model/random.hpp"

namespace anemone::model {
namespace {

void expectNoOverlapInsideTheAnnulus(const DiscLayout& layout, const PhyllotaxisParams& p) {
    for (std::size_t i = 0; i < layout.centers.size(); ++i) {
        const double r = glm::length(layout.centers[i]);
        EXPECT_GE(r - layout.radii[i], p.mouthRadius - 1e-12) << i;
        EXPECT_LE(r + layout.radii[i], p.discRadius + 1e-12) << i;
        for (std::size_t j = 0; j < i; ++j) {
            EXPECT_GE(glm::length(layout.centers[i] - layout.centers[j]),
                      (layout.radii[i] + layout.radii[j]) * (1 - 1e-9))
                << i << " and " << j;
        }
    }
}

// The test disc: mouth 1 cm, rim 5 cm, bases 2 -> 3 mm (docs/species.md gives its numbers).
PhyllotaxisParams testDisc() {
    PhyllotaxisParams p;
    p.mouthRadius = 0.01;
    p.discRadius = 0.05;
    p.baseRadiusAtMouth = 0.002;
    p.baseRadiusAtRim = 0.003;
    return p;
}

TEST(Phyllotaxis, FilledDiscHasNoOverlapAndAStatedPackingDensity) {
    const PhyllotaxisParams p = testDisc();
    const DiscLayout layout = spiralPhyllotaxis(p);
    expectNoOverlapInsideTheAnnulus(layout, p);
    // docs/species.md states it: a filled disc covers about half its annulus.
    EXPECT_GT(layout.packingDensity(p), 0.45) << layout.centers.size() << " bases";
    EXPECT_LT(layout.packingDensity(p), 0.9069);  // the densest packing of equal circles
    EXPECT_GT(layout.centers.size(), 50u);
}

TEST(Phyllotaxis, CountsMatchTheParameters) {
    PhyllotaxisParams p;
    for (int count : {1, 10, 40, 96}) {
        p.count = count;
        const DiscLayout layout = spiralPhyllotaxis(p);
        EXPECT_EQ(layout.centers.size(), static_cast<std::size_t>(count));
        expectNoOverlapInsideTheAnnulus(layout, p);
    }
    // More than fit: as many as fit, still without overlap.
    p.count = 100000;
    const DiscLayout full = spiralPhyllotaxis(p);
    p.count = 0;
    EXPECT_EQ(full.centers.size(), spiralPhyllotaxis(p).centers.size());
}

// Cycles from the rim inwards: rings, the first touching the rim, each inside the one before,
// the bases of a ring evenly spaced and fewer than its outer neighbour's; no overlap; a count
// fills the outer rings first.
TEST(TentacleCycles, RingsFromTheRimInwardsFillTheDiscWithoutOverlap) {
    PhyllotaxisParams p = testDisc();
    const DiscLayout layout = tentacleCycles(p);
    expectNoOverlapInsideTheAnnulus(layout, p);
    std::vector<double> ringRadius;  // placement order: from the rim in
    std::vector<std::size_t> ringCount;
    for (const Vec2& c : layout.centers) {
        const double r = glm::length(c);
        if (ringRadius.empty() || std::abs(r - ringRadius.back()) > 1e-9) {
            ringRadius.push_back(r);
            ringCount.push_back(0);
        }
        ++ringCount.back();
    }
    ASSERT_GE(ringRadius.size(), 4u) << "rings from the rim to the mouth";
    EXPECT_NEAR(ringRadius.front() + layout.radii.front(), p.discRadius, 1e-12) << "on the rim";
    for (std::size_t k = 1; k < ringRadius.size(); ++k) {
        EXPECT_LT(ringRadius[k], ringRadius[k - 1]);
        EXPECT_LT(ringCount[k], ringCount[k - 1]);
    }
    // The innermost ring leaves no room for another before the mouth.
    const double innermost = ringRadius.back() - layout.radii.back();
    EXPECT_LT(innermost - p.mouthRadius, 2.0 * p.baseRadiusAtRim);
    EXPECT_GT(layout.packingDensity(p), 0.45);
    // A count: the outer rings as before, then the rest.
    p.count = int(ringCount[0] + ringCount[1] / 2);
    const DiscLayout some = tentacleCycles(p);
    ASSERT_EQ(some.centers.size(), std::size_t(p.count));
    for (std::size_t i = 0; i < ringCount[0]; ++i) EXPECT_EQ(some.centers[i], layout.centers[i]);
    expectNoOverlapInsideTheAnnulus(some, p);
    std::printf("cycles: %zu rings, %zu bases, %zu on the rim, packing %.2f\n", ringRadius.size(),
                layout.centers.size(), ringCount[0], layout.packingDensity(p));
}

TEST(Phyllotaxis, TheSameParametersGiveTheSameLayout) {
    PhyllotaxisParams p;
    p.count = 60;
    const DiscLayout a = spiralPhyllotaxis(p), b = spiralPhyllotaxis(p);
    EXPECT_EQ(a.centers, b.centers);
    EXPECT_EQ(a.radii, b.radii);
}

TEST(Phyllotaxis, BasesGrowFromTheMouthOutwards) {
    PhyllotaxisParams p;
    p.baseRadiusAtMouth = 0.0015;
    p.baseRadiusAtRim = 0.004;
    const DiscLayout layout = spiralPhyllotaxis(p);
    expectNoOverlapInsideTheAnnulus(layout, p);
    double inner = 1e9, outer = 0;
    for (double r : layout.radii) {
        inner = std::min(inner, r);
        outer = std::max(outer, r);
    }
    EXPECT_LT(inner, 0.0022);
    EXPECT_GT(outer, 0.0035);
}

TEST(Species, FourPresetsBuildAnemonesWithTheirRealSizes) {
    ASSERT_EQ(anemoneSpecies().size(), 4u);
    for (const AnemoneSpecies& species : anemoneSpecies()) {
        WorldDesc world;
        const AnemoneFibers a = addAnemone(world, species, {});
        EXPECT_GT(a.tentacleCount, 10) << species.name;
        if (species.tentacleCount > 0) {
            EXPECT_EQ(a.tentacleCount, species.tentacleCount) << species.name;
        }
        EXPECT_EQ(world.fibers.size(), 1u + static_cast<std::size_t>(a.tentacleCount));
        // The foot is as tall and as wide as the species says.
        const FiberDesc& foot = world.fibers[a.foot];
        EXPECT_NEAR(foot.restNodes.back().z, species.footHeight, 1e-12) << species.name;
        EXPECT_NEAR(foot.radii.back(), species.footRadius, 1e-12);
        for (int k = 0; k < a.tentacleCount; ++k) {
            const FiberDesc& t = world.fibers[a.firstTentacle + static_cast<FiberId>(k)];
            EXPECT_EQ(t.anchorFiber, static_cast<int>(a.foot));
            EXPECT_NEAR(t.restNodes[0].z, species.footHeight, 1e-12);  // on the oral disc
            EXPECT_TRUE(validate(t).empty()) << validate(t);
        }
        EXPECT_NE(findAnemoneSpecies(species.name), nullptr);
        World built(world);  // every preset is a valid world
        built.step();
        EXPECT_LT(built.maxSegmentLengthError(), 1e-12);
    }
    EXPECT_EQ(findAnemoneSpecies("no-such-anemone"), nullptr);
}

TEST(Species, TheSameSeedGivesTheSameAnemone) {
    const AnemoneSpecies& s = *findAnemoneSpecies("stomphia-coccinea");
    WorldDesc a, b, c;
    addAnemone(a, s, {{0, 0, 0}, 1.0, 0.0, 7, -1, std::nullopt});
    addAnemone(b, s, {{0, 0, 0}, 1.0, 0.0, 7, -1, std::nullopt});
    addAnemone(c, s, {{0, 0, 0}, 1.0, 0.0, 8, -1, std::nullopt});
    ASSERT_EQ(a.fibers.size(), b.fibers.size());
    for (std::size_t i = 0; i < a.fibers.size(); ++i)
        EXPECT_EQ(a.fibers[i].restNodes, b.fibers[i].restNodes);
    EXPECT_NE(a.fibers[1].restNodes, c.fibers[1].restNodes);
}

TEST(Species, TentacleRootsStayOnTheFootTopWhileTheFootBends) {
    WorldDesc desc;
    const AnemoneFibers a = addAnemone(desc, *findAnemoneSpecies("actinia-fragacea"),
                                       {{0, 0, 0}, 1.0, 0.0, 3, 40, std::nullopt});
    Singularity current;
    current.kind = SingularityKind::Directional;
    current.axis = Vec3{1, 0, 0};
    current.phi = 0.15;
    desc.field.singularities.push_back(current);
    World world(desc);
    std::vector<double> restDistance;
    for (int k = 0; k < a.tentacleCount; ++k) {
        restDistance.push_back(
            glm::length(desc.fibers[a.firstTentacle + static_cast<FiberId>(k)].restNodes[0] -
                        desc.fibers[a.foot].restNodes.back()));
    }
    for (int step = 0; step < 60; ++step) world.step();
    const int top = world.nodeCount(a.foot) - 1;
    const Vec3 footTop = world.nodePosition(a.foot, top);
    EXPECT_GT(footTop.x, 1e-3);  // the foot leans with the current
    const NodeFrame frame = world.nodeFrame(a.foot, top);
    for (int k = 0; k < a.tentacleCount; ++k) {
        const Vec3 root = world.nodePosition(a.firstTentacle + static_cast<FiberId>(k), 0);
        EXPECT_NEAR(glm::length(root - footTop), restDistance[static_cast<std::size_t>(k)], 1e-12);
        EXPECT_NEAR(glm::dot(root - footTop, frame.tangent), 0.0, 1e-12);  // in the disc's plane
    }
}

TEST(Seagrass, AMeadowHasTheShootsItsDensityAsksFor) {
    WorldDesc world;
    SeagrassParams grass;
    MeadowParams meadow;
    meadow.sizeX = 2.0;
    meadow.sizeY = 1.0;
    meadow.shootsPerSquareMetre = 50.0;
    const std::size_t blades = addSeagrassMeadow(world, grass, meadow);
    // A jittered grid fits the density to within a row: 2 m^2 at 50 per m^2 is 100 +- 5 shoots.
    EXPECT_EQ(blades % static_cast<std::size_t>(grass.bladesPerShoot), 0u);
    EXPECT_NEAR(static_cast<double>(blades / static_cast<std::size_t>(grass.bladesPerShoot)), 100.0,
                5.0);
    EXPECT_EQ(world.fibers.size(), blades);
    for (const FiberDesc& f : world.fibers) {
        EXPECT_LE(std::abs(f.restNodes[0].x), 1.0);
        EXPECT_LE(std::abs(f.restNodes[0].y), 0.5);
        const double length = glm::length(f.restNodes.back() - f.restNodes.front());
        EXPECT_NEAR(length, grass.bladeLength, grass.bladeLength * grass.bladeLengthJitter + 1e-12);
        EXPECT_LT(f.density, 1025.0);  // floats upright
    }
    // Buoyant blades stand up in still water and stay within their rest shape.
    World w(world);
    for (int k = 0; k < 20; ++k) w.step();
    EXPECT_LT(w.maxSegmentLengthError(), 1e-12);
}

}  // namespace
}  // namespace anemone::model

namespace anemone::model {
namespace {

TEST(GuidedPlant, AFiberWithOneGuideBendsExactlyLikeIt) {
    WorldDesc desc;
    FiberDesc guide;
    guide.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, 10, 0.05);
    guide.radii.assign(10, 0.003);
    guide.stiffness = 4e6;
    desc.fibers.push_back(guide);
    FiberDesc twin = guide;
    for (Vec3& p : twin.restNodes) p += Vec3{0.1, 0, 0};
    twin.guides = {0};
    twin.guideWeights = {2.0};  // normalised
    desc.fibers.push_back(twin);
    FiberDesc other = guide;
    for (Vec3& p : other.restNodes) p += Vec3{0, 0.3, 0};
    desc.fibers.push_back(other);
    FiberDesc between = guide;
    for (Vec3& p : between.restNodes) p += Vec3{0, 0.15, 0};
    between.guides = {0, 2};
    between.guideWeights = {1.0, 1.0};
    desc.fibers.push_back(between);
    Singularity flow;
    flow.kind = SingularityKind::Directional;
    flow.axis = Vec3{1, 0, 0};
    flow.phi = 0.2;
    desc.field.singularities.push_back(flow);
    World world(desc);
    world.setExternalForce(2, 9, {0, -0.05, 0});  // the second guide also bends sideways
    for (int k = 0; k < 40; ++k) world.step();
    EXPECT_GT(world.nodePosition(0, 9).x, 0.02);  // the guide bent
    for (int i = 0; i < 10; ++i) {
        EXPECT_NEAR(
            glm::length(world.nodePosition(1, i) - world.nodePosition(0, i) - Vec3{0.1, 0, 0}), 0.0,
            1e-12);
    }
    // Halfway: the average bend of the two guides.
    const Vec3 a = world.nodePosition(0, 9) - world.nodePosition(0, 0);
    const Vec3 b = world.nodePosition(2, 9) - world.nodePosition(2, 0);
    const Vec3 m = world.nodePosition(3, 9) - world.nodePosition(3, 0);
    EXPECT_LT(b.y, -0.01);
    EXPECT_GT(m.y, b.y);
    EXPECT_LT(m.y, a.y);
    EXPECT_LT(world.maxSegmentLengthError(), 1e-12);
}

TEST(GuidedPlant, Figure18PlantHasItsGuidesAndInterpolatedFibers) {
    WorldDesc desc;
    GuidedPlantParams p;
    const GuidedPlantFibers plant = addGuidedPlant(desc, p);
    EXPECT_EQ(plant.guides, 50);
    EXPECT_EQ(plant.interpolated, 200);
    ASSERT_EQ(desc.fibers.size(), 250u);
    for (int k = 0; k < plant.interpolated; ++k) {
        const FiberDesc& f = desc.fibers[plant.firstInterpolated + static_cast<FiberId>(k)];
        EXPECT_EQ(f.guides.size(), 3u);
        EXPECT_EQ(f.radii, std::vector<double>(10, 0.003));
    }
    World world(desc);
    for (int k = 0; k < 60; ++k) world.step();
    // Heavier than water: guides and interpolated stems droop alike.
    double guideTip = 0, interpolatedTip = 0;
    for (int k = 0; k < 50; ++k)
        guideTip += world.nodePosition(plant.firstGuide + static_cast<FiberId>(k), 9).z / 50;
    for (int k = 0; k < 200; ++k)
        interpolatedTip +=
            world.nodePosition(plant.firstInterpolated + static_cast<FiberId>(k), 9).z / 200;
    EXPECT_LT(guideTip, 0.44);  // below the 0.45 m of a stem standing up
    EXPECT_NEAR(interpolatedTip, guideTip, 0.05);
}

}  // namespace
}  // namespace anemone::model

namespace anemone::model {
namespace {

TEST(Scatter, PointsKeepTheirSpacingStandOnTheGroundAndAvoidRocks) {
    Obstacles ground;
    TerrainParams tp;
    tp.sizeX = tp.sizeY = 2.0;
    ground.terrain = makePerlinTerrain(tp);
    ground.rocks.push_back(Rock{{0, 0, 0}, 0.3, 0.2, 1.5, 1});
    ScatterParams p;
    p.sizeX = p.sizeY = 1.5;
    p.count = 30;
    p.spacing = 0.12;
    p.clearance = 0.05;
    p.ground = &ground;
    const std::vector<Vec3> points = scatterOnGround(p);
    EXPECT_EQ(points.size(), 30u);
    Vec3 outward;
    for (std::size_t i = 0; i < points.size(); ++i) {
        EXPECT_NEAR(points[i].z, ground.terrain->heightAt(points[i].x, points[i].y), 1e-12);
        Obstacles rockOnly;
        rockOnly.rocks = ground.rocks;
        EXPECT_GE(rockOnly.signedDistance(points[i], outward), 0.05);
        for (std::size_t j = 0; j < i; ++j) {
            EXPECT_GE(glm::length(glm::dvec2(points[i]) - glm::dvec2(points[j])), 0.12);
        }
    }
    EXPECT_EQ(scatterOnGround(p), points);  // same seed, same places
}

// The hash grid (src/model/point_grid.hpp) must choose exactly as testing every try against every
// placed point did: the same points, to the bit, from the same seed.
TEST(Scatter, TheHashGridChoosesExactlyAsTheAllPairsLoop) {
    ScatterParams p;
    p.sizeX = 3.0;
    p.sizeY = 2.0;
    p.count = 600;
    p.spacing = 0.07;
    p.seed = 11;
    std::vector<Vec3> expected;
    anemone::detail::Random random(p.seed);
    for (int a = 0; a < 200 * p.count && static_cast<int>(expected.size()) < p.count; ++a) {
        const Vec3 q = p.center + Vec3{random.uniform(-0.5, 0.5) * p.sizeX,
                                       random.uniform(-0.5, 0.5) * p.sizeY, 0.0};
        bool ok = true;
        for (const Vec3& other : expected) {
            if (glm::length(Vec3{q.x - other.x, q.y - other.y, 0.0}) < p.spacing) ok = false;
        }
        if (ok) expected.push_back(q);
    }
    EXPECT_GT(expected.size(), 300u);  // crowded enough that many tries are rejected
    EXPECT_EQ(scatterOnGround(p), expected);
}

TEST(GuidedPlant, EachInterpolatedFiberFollowsItsThreeNearestGuides) {
    WorldDesc world;
    GuidedPlantParams p;
    p.guides = 400;
    p.interpolated = 2000;
    p.nodeCount = 3;
    const GuidedPlantFibers out = addGuidedPlant(world, p);
    for (int k = 0; k < out.interpolated; ++k) {
        const FiberDesc& f = world.fibers[out.firstInterpolated + static_cast<FiberId>(k)];
        std::vector<std::pair<double, FiberId>> all;
        for (int g = 0; g < out.guides; ++g) {
            const FiberId id = out.firstGuide + static_cast<FiberId>(g);
            all.push_back({glm::length(world.fibers[id].restNodes[0] - f.restNodes[0]), id});
        }
        std::sort(all.begin(), all.end());
        ASSERT_EQ(f.guides.size(), 3u);
        for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(f.guides[j], all[j].second) << k << " " << j;
    }
}

}  // namespace
}  // namespace anemone::model
