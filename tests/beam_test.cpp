// The beam bending law (docs/validation.md): Euler-Bernoulli's closed forms in both precisions,
// the same equilibrium in both solver modes, and the scene format's keys for it. The large
// deflections and the drag-bent blades are checked against SciPy in
// python/tests/test_validation.py.
#include <gtest/gtest.h>

#include <anemone/scene.hpp>
#include <anemone/world.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <tuple>

namespace anemone {
namespace {

constexpr double kLength = 0.5, kRadius = 0.005, kYoung = 1e8;  // sways at 1.2 Hz
constexpr int kNodes = 40;

double bendingStiffness() {
    return kYoung * std::numbers::pi * std::pow(kRadius, 4) / 4.0;
}

// The round cantilever on the z axis.
FiberDesc cantileverFiber() {
    FiberDesc f;
    f.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, kNodes, kLength / (kNodes - 1));
    f.radii.assign(kNodes, kRadius);
    f.youngModulus = kYoung;
    return f;
}

// A round cantilever on the z axis in still water, neutrally buoyant: only host forces load it.
World cantilever(SolverMode mode, Precision precision) {
    WorldSettings settings;
    settings.solver.bending = BendingLaw::Beam;
    settings.solver.mode = mode;
    settings.solver.precision = precision;
    settings.solver.relaxation = 0.3;
    // Dynamic: the quadratic drag damps nothing in still water, and the joints' own damping
    // settles the sway in a few periods.
    settings.fluid.drag = DragModel::Quadratic;
    settings.solver.structuralDamping = 1.0;
    World world(settings);
    world.addFiber(cantileverFiber());
    return world;
}

// Steps until the tip stops moving (or `limit` steps); returns the tip.
Vec3 settle(World& world, int limit = 5000) {
    Vec3 tip = world.nodePosition(0, kNodes - 1);
    for (int step = 0; step < limit; ++step) {
        world.step();
        const Vec3 now = world.nodePosition(0, kNodes - 1);
        if (glm::length(now - tip) < 1e-12) return now;
        tip = now;
    }
    return tip;
}

struct LawCase {
    SolverMode mode;
    Precision precision;
    double tolerance;  // relative, on the tip deflection
};

class BeamLaw : public ::testing::TestWithParam<LawCase> {};

TEST_P(BeamLaw, TipLoadDeflectsAsPLCubedOverThreeEI) {
    const LawCase c = GetParam();
    World world = cantilever(c.mode, c.precision);
    const double EI = bendingStiffness();
    const double load = 3.0 * EI * 1e-3 / (kLength * kLength);  // deflection 1e-3 L
    world.setExternalForce(0, kNodes - 1, {load, 0, 0});
    const Vec3 tip = settle(world);
    const double expected = load * std::pow(kLength, 3) / (3.0 * EI);
    EXPECT_NEAR(tip.x / expected, 1.0, c.tolerance);
    EXPECT_NEAR(tip.y, 0.0, 1e-12);
}

TEST_P(BeamLaw, UniformLoadDeflectsAsQLToTheFourthOverEightEI) {
    const LawCase c = GetParam();
    World world = cantilever(c.mode, c.precision);
    const double EI = bendingStiffness();
    const double q = 8.0 * EI * 1e-3 / std::pow(kLength, 3);
    const double h = kLength / (kNodes - 1);
    for (int i = 1; i < kNodes; ++i)  // the trapezoidal rule's lumping: half a segment on the tip
        world.setExternalForce(0, i, {q * h * (i == kNodes - 1 ? 0.5 : 1.0), 0, 0});
    const Vec3 tip = settle(world);
    EXPECT_NEAR(tip.x / (q * std::pow(kLength, 4) / (8.0 * EI)), 1.0, c.tolerance);
}

INSTANTIATE_TEST_SUITE_P(ModesAndPrecisions, BeamLaw,
                         ::testing::Values(LawCase{SolverMode::Paper, Precision::Double, 5e-3},
                                           LawCase{SolverMode::Paper, Precision::Single, 6e-3},
                                           LawCase{SolverMode::Dynamic, Precision::Double, 5e-3},
                                           LawCase{SolverMode::Dynamic, Precision::Single, 6e-3}),
                         [](const ::testing::TestParamInfo<LawCase>& param) {
                             return std::string(nameOf(param.param.mode)) + "_" +
                                    std::string(nameOf(param.param.precision));
                         });

// The quasi-static solve under the loads a meadow feels, with the world's default relaxation
// and turn limit (docs/paper-map.md#adaptive-relaxation): it converges, and to the elastica. The
// references are solve_bvp's (python/validation/convergence.py, elastica_tip): the tip across and
// along the beam over L, for P L^2 / (E I) = 100 and q L^3 / (E I) = 1000.
struct StrongLoad {
    bool uniform;
    double load, across, along;
};

class StrongLoads : public ::testing::TestWithParam<std::tuple<StrongLoad, Precision>> {};

TEST_P(StrongLoads, TheDefaultSettingsConvergeToTheElastica) {
    const auto [c, precision] = GetParam();
    WorldSettings settings;
    settings.solver.bending = BendingLaw::Beam;
    settings.solver.precision = precision;
    settings.solver.threads = 1;
    World world(settings);
    world.addFiber(cantileverFiber());
    const double EI = bendingStiffness(), h = kLength / (kNodes - 1);
    if (c.uniform) {
        const double q = c.load * EI / std::pow(kLength, 3);
        for (int i = 1; i < kNodes; ++i)
            world.setExternalForce(0, i, {q * h * (i == kNodes - 1 ? 0.5 : 1.0), 0, 0});
    } else {
        world.setExternalForce(0, kNodes - 1, {c.load * EI / (kLength * kLength), 0, 0});
    }
    const double tolerance = (precision == Precision::Double ? 1e-9 : 2e-6) * kLength;
    Vec3 tip = world.nodePosition(0, kNodes - 1);
    int steps = 0;
    for (; steps < 3000; ++steps) {
        world.step();
        const Vec3 now = world.nodePosition(0, kNodes - 1);
        const bool still = glm::length(now - tip) < tolerance;
        tip = now;
        if (still) break;
    }
    EXPECT_LT(steps, 3000) << "did not settle";
    EXPECT_TRUE(world.step().ok());  // settled: no flip, no clamp
    EXPECT_NEAR(tip.x / kLength, c.across, 5e-3);
    EXPECT_NEAR(tip.z / kLength, c.along, 5e-3);
}

INSTANTIATE_TEST_SUITE_P(
    TipAndUniform, StrongLoads,
    ::testing::Combine(::testing::Values(StrongLoad{false, 100.0, 0.941421, 0.141421},
                                         StrongLoad{true, 1000.0, 0.981141, 0.045986}),
                       ::testing::Values(Precision::Double, Precision::Single)),
    [](const auto& param) {
        return std::string(std::get<0>(param.param).uniform ? "uniform" : "tip") + "_" +
               std::string(nameOf(std::get<1>(param.param)));
    });

TEST(BeamLaw, TheDiscreteErrorIsSecondOrderInTheSpacing) {
    // With the root's joint standing for half a segment the tip deflection is the trapezoidal
    // rule's sum of the moment, exact up to O(h^2); a full segment there would make it O(h).
    const double EI = bendingStiffness();
    const double load = 3.0 * EI * 1e-3 / (kLength * kLength);
    const double expected = load * std::pow(kLength, 3) / (3.0 * EI);
    double errors[2];
    const int counts[2] = {11, 21};
    for (int k = 0; k < 2; ++k) {
        WorldSettings settings;
        settings.solver.bending = BendingLaw::Beam;
        World world(settings);
        FiberDesc f;
        f.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, counts[k], kLength / (counts[k] - 1));
        f.radii.assign(std::size_t(counts[k]), kRadius);
        f.youngModulus = kYoung;
        world.addFiber(f);
        world.setExternalForce(0, counts[k] - 1, {load, 0, 0});
        for (int step = 0; step < 200; ++step) world.step();
        errors[k] = std::abs(world.nodePosition(0, counts[k] - 1).x / expected - 1.0);
    }
    EXPECT_NEAR(std::log2(errors[0] / errors[1]), 2.0, 0.1);
}

TEST(BeamLaw, AFlatSectionBendsAsItsThicknessCubed) {
    // I = w t^3 / 12: half the thickness, eight times the deflection.
    double tips[2];
    const double thickness[2] = {2e-3, 1e-3};
    for (int k = 0; k < 2; ++k) {
        WorldSettings settings;
        settings.solver.bending = BendingLaw::Beam;
        World world(settings);
        FiberDesc f;
        f.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, kNodes, kLength / (kNodes - 1));
        f.radii.assign(kNodes, kRadius);
        f.youngModulus = kYoung;
        f.thickness = thickness[k];
        world.addFiber(f);
        world.setExternalForce(0, kNodes - 1, {1e-9, 0, 0});  // small: 1e-4 L at most
        tips[k] = settle(world).x;
    }
    EXPECT_NEAR(tips[1] / tips[0], 8.0, 8.0 * 1e-3);
}

TEST(BeamLaw, ThePaperLawIsTheDefaultAndIgnoresTheModulus) {
    // Two worlds that differ only in E step to the same bits under the paper's law.
    Vec3 tips[2];
    for (int k = 0; k < 2; ++k) {
        World world;
        FiberDesc f;
        f.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, 10, 0.05);
        f.radii.assign(10, 0.004);
        f.stiffness = 2e5;
        f.youngModulus = k == 0 ? 1e3 : 1e9;
        world.addFiber(f);
        world.setExternalForce(0, 9, {1e-3, 0, 0});
        for (int step = 0; step < 20; ++step) world.step();
        tips[k] = world.nodePosition(0, 9);
    }
    EXPECT_EQ(tips[0], tips[1]);
}

TEST(BeamLaw, ACurvedFiberReturnsToItsRestShapeWhenTheLoadGoes) {
    for (const SolverMode mode : enumerators<SolverMode>()) {
        WorldSettings settings;
        settings.solver.bending = BendingLaw::Beam;
        settings.solver.mode = mode;
        settings.solver.structuralDamping = 1.0;
        settings.fluid.drag = DragModel::Quadratic;  // still water: no drag at all
        World world(settings);
        FiberDesc curved;
        curved.restNodes = {{0, 0, 0}, {0.01, 0, 0.1}, {0.04, 0.01, 0.19}, {0.09, 0.03, 0.26}};
        curved.radii = {0.005, 0.004, 0.003, 0.002};
        curved.youngModulus = 1e8;
        world.addFiber(curved);
        world.setExternalForce(0, 3, {0, 0.05, 0});
        for (int k = 0; k < 50; ++k) world.step();
        EXPECT_GT(glm::length(world.nodePosition(0, 3) - curved.restNodes[3]), 1e-3)
            << nameOf(mode);
        world.clearExternalForces();
        for (int k = 0; k < 400; ++k) world.step();
        for (int i = 0; i < 4; ++i) {
            EXPECT_LT(glm::length(world.nodePosition(0, i) - curved.restNodes[std::size_t(i)]),
                      1e-9)
                << nameOf(mode) << " node " << i;
        }
    }
}

TEST(BeamLaw, AFiberBreaksWhereTheForceItCarriesPassesItsThreshold) {
    // The force carried to node i is the sum of the loads above it: a tip load P reaches every
    // node, so the lowest one (the root's joint) breaks first.
    WorldSettings settings;
    settings.solver.bending = BendingLaw::Beam;
    World world(settings);
    FiberDesc f;
    f.restNodes = straightNodes({0, 0, 0}, {0, 0, 1}, 10, 0.05);
    f.radii.assign(10, 0.005);
    f.youngModulus = 1e8;
    f.breakingForce = 0.5;
    world.addFiber(f);
    world.setExternalForce(0, 9, {0.4, 0, 0});
    for (int k = 0; k < 10; ++k) world.step();
    EXPECT_EQ(world.brokenAt(0), 10);  // 0.4 N < 0.5 N
    world.setExternalForce(0, 9, {0.6, 0, 0});
    world.step();
    EXPECT_EQ(world.brokenAt(0), 1);
}

TEST(BeamLaw, EveryShippedSceneRunsFiniteWithExactLengthsInBothModes) {
    // Anchored tentacles, terrain and rock contacts, interpolated plants, fish: everything the
    // scenes hold, under the beam law.
    int scenes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(ANEMONE_SOURCE_DIR "/scenes")) {
        if (entry.path().extension() != ".toml") continue;
        for (const SolverMode mode : enumerators<SolverMode>()) {
            SceneLoadResult loaded = loadSceneFile(entry.path());
            ASSERT_TRUE(loaded.scene) << entry.path();
            WorldDesc desc = loaded.scene->world;
            desc.settings.solver.bending = BendingLaw::Beam;
            desc.settings.solver.mode = mode;
            World world(desc);
            StepReport report;
            for (int k = 0; k < 10; ++k) report = world.step();
            EXPECT_EQ(report.nanGuardCount, 0u) << entry.path().filename() << " " << nameOf(mode);
            EXPECT_LT(world.maxSegmentLengthError(), 1e-9)
                << entry.path().filename() << " " << nameOf(mode);
            for (FiberId fiber = 0; fiber < world.fiberCount(); ++fiber) {
                const Vec3 tip = world.nodePosition(fiber, world.nodeCount(fiber) - 1);
                ASSERT_TRUE(std::isfinite(tip.x) && std::isfinite(tip.y) && std::isfinite(tip.z))
                    << entry.path().filename() << " " << nameOf(mode) << " fiber " << fiber;
            }
        }
        ++scenes;
    }
    EXPECT_GE(scenes, 13);
}

TEST(BeamLaw, SceneFilesSetTheLawAndTheMaterial) {
    const char* text = R"(
[solver]
bending = "beam"
[[fiber]]
nodes = [[0, 0, 0], [0, 0, 0.1], [0, 0, 0.2]]
radius = 0.003
young_modulus = 2.5e7
thickness = 4e-4
[[seagrass]]
size = [0.2, 0.2]
shoot_density = 50
young_modulus = 3e8
blade_thickness = 2e-4
[[anemone]]
species = "actinia-fragacea"
position = [1, 0, 0]
tentacle_young_modulus = 2e4
foot_young_modulus = 5e4
)";
    const SceneLoadResult r = parseScene(text, "beam.toml");
    ASSERT_TRUE(r.scene.has_value());
    EXPECT_TRUE(r.diagnostics.empty());
    const WorldDesc& world = r.scene->world;
    EXPECT_EQ(world.settings.solver.bending, BendingLaw::Beam);
    EXPECT_EQ(world.fibers[0].youngModulus, 2.5e7);
    EXPECT_EQ(world.fibers[0].thickness, 4e-4);
    bool blade = false, tentacle = false, foot = false;
    for (const FiberDesc& f : world.fibers) {
        if (f.look.group == "seagrass blade") blade = f.youngModulus == 3e8 && f.thickness == 2e-4;
        if (f.look.group == "actinia-fragacea tentacle") tentacle = f.youngModulus == 2e4;
        if (f.look.group == "actinia-fragacea foot") foot = f.youngModulus == 5e4;
    }
    EXPECT_TRUE(blade && tentacle && foot);
}

TEST(BeamLaw, BadMaterialValuesAreLocatedErrors) {
    const char* text = R"(
[solver]
bending = "elastic"
[[fiber]]
nodes = [[0, 0, 0], [0, 0, 0.1]]
radius = 0.003
young_modulus = -1
thickness = -0.1
)";
    const SceneLoadResult r = parseScene(text, "bad.toml");
    EXPECT_FALSE(r.scene.has_value());
    std::string all;
    for (const Diagnostic& d : r.diagnostics) all += d.format() + "\n";
    EXPECT_EQ(r.diagnostics.size(), 3u) << all;
    EXPECT_NE(all.find("bad.toml:3:11"), std::string::npos) << all;
    EXPECT_NE(all.find("\"paper\", \"beam\""), std::string::npos) << all;
    EXPECT_NE(all.find("bad.toml:7:17"), std::string::npos) << all;
    EXPECT_NE(all.find("bad.toml:8:13"), std::string::npos) << all;
}

}  // namespace
}  // namespace anemone

// The articulated-body recursion against the dense matrix it eliminates: a curved chain with
// random bends, rates, loads and masses, in every direction.
#include "fiber/beam_dynamics.hpp"

namespace anemone {
namespace {

TEST(BeamDynamics, TheRecursionSolvesTheDenseSystem) {
    std::uint64_t seed = 12345;
    auto uniform = [&](double lo, double hi) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        return lo + (hi - lo) * double(seed >> 11) / double(1ull << 53);
    };
    for (int trial = 0; trial < 20; ++trial) {
        const int count = 1 + trial;
        std::vector<detail::BeamJoint> joints(static_cast<std::size_t>(count));
        std::vector<detail::BeamNode> nodes(static_cast<std::size_t>(count));
        Vec3 at{0, 0, 0};
        for (int k = 0; k < count; ++k) {
            detail::BeamJoint& j = joints[std::size_t(k)];
            j.pivot = at;
            const Vec3 along = glm::normalize(Vec3{uniform(-0.5, 0.5), uniform(-0.5, 0.5), 1.0});
            j.axisU = glm::normalize(glm::cross(along, Vec3{1, 0, 0}));
            j.axisV = glm::cross(along, j.axisU);
            j.stiffness = uniform(0.1, 10.0);
            j.phiU = uniform(-0.2, 0.2);
            j.phiV = uniform(-0.2, 0.2);
            j.targetU = uniform(-0.2, 0.2);
            j.targetV = uniform(-0.2, 0.2);
            j.rateU = uniform(-1, 1);
            j.rateV = uniform(-1, 1);
            at += uniform(0.02, 0.1) * along;
            nodes[std::size_t(k)] = {at, uniform(0.01, 1.0), uniform(0.0, 2.0)};
        }
        std::vector<detail::BeamJoint> dense = joints, recursive = joints;
        detail::BeamScratch scratch;
        ASSERT_TRUE(detail::denseBeamStep(dense, nodes, 0.005, 0.3, scratch));
        ASSERT_TRUE(detail::stepBeamJoints(recursive, nodes, 0.005, 0.3, scratch));
        for (int k = 0; k < count; ++k) {
            const auto& a = dense[std::size_t(k)];
            const auto& b = recursive[std::size_t(k)];
            const double scale = std::max(std::abs(a.rateU) + std::abs(a.rateV), 1.0);
            EXPECT_NEAR(a.rateU, b.rateU, 1e-10 * scale) << count << " joints, joint " << k;
            EXPECT_NEAR(a.rateV, b.rateV, 1e-10 * scale) << count << " joints, joint " << k;
            EXPECT_NEAR(a.phiU, b.phiU, 1e-12) << count << " joints, joint " << k;
        }
    }
}

}  // namespace
}  // namespace anemone
