// Canopies (docs/flow.md#canopies): the fibers on a terrain summed into columns of frontal area,
// the current inside them decaying as Nepf et al. (2007)'s penetration depth says, sparse stands
// nearly unsheltered and dense ones sheltered, blades deep in a meadow bending less than those at
// its edge, and the canopy following the fibers as they bend.
#include <anemone/field.hpp>
#include <anemone/scene.hpp>
#include <anemone/world.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <memory>

namespace anemone {
namespace {

constexpr double kStemRadius = 0.002, kStemHeight = 0.3;

Terrain flatTerrain() {
    Terrain t;
    t.origin = {-1, -1};
    t.cellSize = 0.1;
    t.countX = t.countY = 21;  // 2 m by 2 m: 8 x 8 columns of 0.25 m
    t.heights.assign(21 * 21, 0.0);
    return t;
}

/// A stand of upright stems `spacing` apart over the square [-half, half]^2, each `nodes` nodes
/// high, on a flat terrain, in a current along x with no seabed but the canopy.
WorldDesc standOfStems(double spacing, double half, int nodes = 7, double stiffness = 1e9) {
    WorldDesc desc;
    desc.obstacles.terrain = flatTerrain();
    desc.settings.seabed.flow = SeabedFlow::Open;
    desc.settings.seabed.boundaryLayer = BoundaryLayer::None;
    const int across = static_cast<int>(std::lround(2.0 * half / spacing));
    for (int i = 0; i < across; ++i) {
        for (int j = 0; j < across; ++j) {
            FiberDesc stem;
            const Vec3 root{-half + (i + 0.5) * spacing, -half + (j + 0.5) * spacing, 0.0};
            stem.restNodes = straightNodes(root, {0, 0, 1}, nodes, kStemHeight / (nodes - 1));
            stem.radii.assign(static_cast<std::size_t>(nodes), kStemRadius);
            stem.stiffness = stiffness;  // the paper's K
            desc.fibers.push_back(std::move(stem));
        }
    }
    Singularity current;
    current.kind = SingularityKind::Directional;
    current.axis.set({1, 0, 0});
    current.phi.set(0.2);
    desc.field.singularities.push_back(current);
    return desc;
}

/// The column whose centre is nearest (x, y).
std::size_t columnAt(const Canopy& canopy, double x, double y) {
    const auto ix = static_cast<std::size_t>((x - canopy.origin.x) / canopy.columnSize);
    const auto iy = static_cast<std::size_t>((y - canopy.origin.y) / canopy.columnSize);
    return iy * static_cast<std::size_t>(canopy.countX) + ix;
}

/// C_D a h of stems `spacing` apart: their frontal area 2 r h per spacing^2 of seabed.
double frontalDrag(double spacing, double dragCoefficient = 1.0) {
    return dragCoefficient * 2.0 * kStemRadius * kStemHeight / (spacing * spacing);
}

TEST(Canopy, AStandOfUprightStemsHasItsHeightAndItsFrontalAreaPerVolume) {
    const WorldDesc desc = standOfStems(0.05, 0.75);
    const Seabed seabed = seabedOf(desc);
    ASSERT_TRUE(seabed.canopy);
    const Canopy& canopy = *seabed.canopy;
    EXPECT_EQ(canopy.countX, 8);
    EXPECT_EQ(canopy.countY, 8);
    EXPECT_DOUBLE_EQ(canopy.columnSize, 0.25);
    // Inside the stand, every column holds 25 stems' worth of frontal area, however it is shared
    // out between the columns around each segment.
    for (const double x : {-0.375, -0.125, 0.125, 0.375}) {
        for (const double y : {-0.375, 0.125}) {
            const std::size_t c = columnAt(canopy, x, y);
            EXPECT_NEAR(canopy.height[c], kStemHeight, 1e-12) << x << ", " << y;
            EXPECT_NEAR(canopy.shelter[c], Canopy::kShelterPerFrontalDrag * frontalDrag(0.05),
                        1e-12)
                << x << ", " << y;
        }
    }
    // Each segment's share reaches the centres round it, no further: a stand that ends half a
    // column from the outer columns' centres leaves them empty.
    const Seabed smaller = seabedOf(standOfStems(0.05, 0.5));
    EXPECT_EQ(smaller.canopy->height[columnAt(canopy, 0.875, 0.875)], 0.0);
    EXPECT_EQ(smaller.canopy->shelter[columnAt(canopy, -0.875, 0.125)], 0.0);
    EXPECT_GT(smaller.canopy->shelter[columnAt(canopy, -0.625, 0.125)], 0.0);
}

TEST(Canopy, TheCurrentInsideDecaysOverNepfsPenetrationDepth) {
    const double spacing = 0.05;  // C_D a h = 0.48: a dense canopy
    WorldDesc desc = standOfStems(spacing, 0.75);
    desc.field.seabed = seabedOf(desc);
    const double aboveSpeed = glm::length(desc.field.velocityAt({0.125, 0.125, 0.5}, 0.0));
    ASSERT_NEAR(aboveSpeed, 0.2, 1e-12);                    // above the canopy, the current itself
    const double cdA = frontalDrag(spacing) / kStemHeight;  // C_D a, 1/m
    const double shelter = Canopy::kShelterPerFrontalDrag * frontalDrag(spacing);
    const auto speedAt = [&](double z) {
        return glm::length(desc.field.velocityAt({0.125, 0.125, z}, 0.0));
    };
    for (const double z : {0.0, 0.05, 0.1, 0.2, 0.29}) {
        EXPECT_NEAR(speedAt(z) / aboveSpeed, std::exp(-shelter * (1.0 - z / kStemHeight)), 1e-12)
            << z;
    }
    // The shear stress, as (du/dz)^2 with the constant mixing length, falls to a tenth of its
    // value at the top 0.23 / (C_D a) below it (Nepf et al. 2007).
    const double penetration = Canopy::kPenetrationDepth / cdA;
    ASSERT_LT(penetration, kStemHeight);
    const auto shear = [&](double z) {
        const double dz = 1e-5;
        const double slope = (speedAt(z + dz) - speedAt(z - dz)) / (2.0 * dz);
        return slope * slope;
    };
    const double top = shear(kStemHeight - 1e-4);
    EXPECT_NEAR(shear(kStemHeight - penetration) / top, 0.1, 2e-3);
}

TEST(Canopy, ASparseStandIsNearlyUnshelteredADenseOneShelters) {
    const auto midCanopySpeed = [](double spacing) {
        WorldDesc desc = standOfStems(spacing, 0.75);
        desc.field.seabed = seabedOf(desc);
        return glm::length(desc.field.velocityAt({0.125, 0.125, 0.5 * kStemHeight}, 0.0)) / 0.2;
    };
    // C_D a h = 0.019 (Nepf's sparse regime is below 0.1) and 1.9.
    EXPECT_GT(midCanopySpeed(0.25), 0.94);
    EXPECT_LT(midCanopySpeed(0.025), 0.01);
}

TEST(Canopy, BladesDeepInAMeadowBendLessThanThoseAtItsEdge) {
    // Stems in a 1 m square meadow, C_D a h = 0.48, in a current along +x.
    const auto tipsAfterASecond = [](CanopyShelter shelter) {
        WorldDesc desc = standOfStems(0.05, 0.5, 7, 3e6);
        desc.settings.canopy.shelter = shelter;
        World world(desc);
        for (int i = 0; i < 20; ++i) world.step();
        std::vector<double> downstream;  // each stem's tip displacement along the current
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            const int top = world.nodeCount(f) - 1;
            downstream.push_back(world.nodePosition(f, top).x - desc.fibers[f].restNodes.back().x);
        }
        return downstream;
    };
    const int across = 20;  // stems along each side
    const auto stem = [&](int i, int j) { return static_cast<std::size_t>(i * across + j); };
    const std::vector<double> sheltered = tipsAfterASecond(CanopyShelter::Exponential);
    const std::vector<double> open = tipsAfterASecond(CanopyShelter::None);
    const std::size_t edge = stem(0, 10), centre = stem(10, 10);  // upstream edge, middle
    EXPECT_GT(open[centre], 0.02);                                // the current bends them
    EXPECT_NEAR(open[edge], open[centre], 1e-12);                 // with no shelter, all alike
    // The canopy's columns share each segment with their neighbours, so its shelter starts over
    // one column at the edge (the real flow adjusts over a few drag lengths 1 / (C_D a), which
    // the model does not have): the middle bends a fifth less than the edge, the edge a quarter
    // less than with no canopy.
    EXPECT_LT(sheltered[centre], 0.85 * sheltered[edge]);
    EXPECT_LT(sheltered[edge], 0.8 * open[edge]);
}

TEST(Canopy, FollowsTheFibersAsTheyBend) {
    WorldDesc desc = standOfStems(0.05, 0.75, 7, 2e4);  // soft: they lie over in the current
    desc.field.singularities[0].phi.set(0.6);
    World world(desc);
    const std::size_t c = columnAt(*world.field().seabed.canopy, 0.125, 0.125);
    const double restHeight = world.field().seabed.canopy->height[c];
    const double restShelter = world.field().seabed.canopy->shelter[c];
    for (int i = 0; i < 20; ++i) world.step();
    const Canopy& bent = *world.field().seabed.canopy;
    EXPECT_LT(bent.height[c], 0.9 * restHeight);    // lower
    EXPECT_LT(bent.shelter[c], 0.9 * restShelter);  // and less in the way, edge on
    // A copy of the World steps as the original, canopy and all, and a saved state restores it.
    World copy(world);
    const WorldState state = world.saveState();
    world.step();
    copy.step();
    EXPECT_EQ(world.nodePosition(0, 6), copy.nodePosition(0, 6));
    const Vec3 next = world.nodePosition(200, 6);
    world.restoreState(state);
    world.step();
    EXPECT_EQ(world.nodePosition(200, 6), next);
}

TEST(Canopy, NoShelterIsTheSeabedAloneBitForBit) {
    WorldDesc desc = standOfStems(0.05, 0.75);
    desc.settings.seabed.flow = SeabedFlow::Solid;
    desc.settings.canopy.shelter = CanopyShelter::None;
    const Seabed none = seabedOf(desc);
    EXPECT_FALSE(none.canopy);
    FlowField field = desc.field;
    field.seabed = none;
    Seabed withoutCanopy = none;
    withoutCanopy.canopy.reset();
    FlowField reference = desc.field;
    reference.seabed = withoutCanopy;
    for (const double z : {0.01, 0.1, 0.2, 0.4}) {
        EXPECT_EQ(field.velocityAt({0.1, 0.2, z}, 0.3), reference.velocityAt({0.1, 0.2, z}, 0.3));
    }
    // Under a canopy the fibers are one family: each shapes the water the others feel.
    desc.settings.canopy.shelter = CanopyShelter::Exponential;
    for (const FiberId family : fiberFamilies(desc)) EXPECT_EQ(family, 0u);
}

TEST(Canopy, AGridTheMemoryBudgetDoesNotHoldIsRefusedAtItsKey) {
    const char* text =
        "[terrain]\nsize = [100.0, 100.0]\ncell_size = 0.5\n\n[canopy]\ncolumn_size = 0.05\n";
    SceneLoadOptions options;
    options.memoryBudget = 64u << 20;  // 4 million columns of 48 bytes do not fit
    const SceneLoadResult result = parseScene(text, "canopy.toml", options);
    EXPECT_FALSE(result.scene);
    ASSERT_FALSE(result.diagnostics.empty());
    const std::string message = result.diagnostics[0].format();
    EXPECT_NE(message.find("canopy.toml:6:15"), std::string::npos) << message;
    EXPECT_NE(message.find("more than the memory budget of 64 MiB); make column_size larger"),
              std::string::npos)
        << message;
    // A World refuses a canopy past the most columns any may have.
    WorldDesc desc = standOfStems(0.5, 0.5);
    desc.settings.canopy.columnSize = 1e-5;
    EXPECT_THROW(World{desc}, std::invalid_argument);
}

}  // namespace
}  // namespace anemone
