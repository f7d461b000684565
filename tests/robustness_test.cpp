// A solver that cannot explode: the dynamic mode's equilibrium and sway, breaking, the step
// report, and a sweep over random extreme scenes in both modes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "test_scenes.hpp"

namespace anemone {
namespace {

// A kelp-like blade in SI units: 12 nodes spaced 5 cm, radius 8 mm -> 3 mm, slightly buoyant.
FiberDesc kelpBlade(Vec3 root = {0, 0, 0}, double stiffness = 8e5) {
    FiberDesc f;
    f.restNodes = straightNodes(root, {0, 0, 1}, 12, 0.05);
    f.radii = linearRadii(12, 0.008, 0.003);
    f.stiffness = stiffness;
    f.exponent = 2.0;
    f.density = 1000.0;
    return f;
}

World kelpInCurrent(SolverMode mode, double speed, double stiffness = 8e5) {
    WorldDesc desc;
    desc.settings.solver.mode = mode;
    desc.fibers.push_back(kelpBlade({0, 0, 0}, stiffness));
    FiberDesc curved = kelpBlade({0.3, 0, 0}, stiffness);
    for (std::size_t i = 0; i < curved.restNodes.size(); ++i) {
        curved.restNodes[i] += Vec3{0.002 * double(i * i), 0.001 * double(i), 0};
    }
    desc.fibers.push_back(curved);
    desc.field.singularities.push_back(test::current({1, 0.3, 0}, speed));
    return World(desc);
}

TEST(DynamicMode, ReachesTheSameEquilibriumAsThePaperMode) {
    World paper = kelpInCurrent(SolverMode::Paper, 0.25);
    World dynamic = kelpInCurrent(SolverMode::Dynamic, 0.25);
    for (int k = 0; k < 600; ++k) {  // 30 s
        paper.step();
        dynamic.step();
    }
    const auto a = test::allPositions(paper), b = test::allPositions(dynamic);
    double worst = 0.0, bend = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        worst = std::max(worst, glm::length(a[i] - b[i]));
        bend = std::max(bend, std::abs(a[i].x - (i < 12 ? 0.0 : 0.3)));
    }
    EXPECT_GT(bend, 0.05);          // the current really bends the blades
    EXPECT_LT(worst, 1e-6 * 0.55);  // equal to 1e-6 of the blade's length
}

TEST(DynamicMode, OvershootsThenSettlesWhereThePaperModeDoesNot) {
    auto tipHistory = [](SolverMode mode) {
        World world = kelpInCurrent(mode, 0.25, 3e6);
        std::vector<double> x;
        for (int k = 0; k < 200; ++k) {
            world.step();
            x.push_back(world.nodePosition(0, 11).x);
        }
        return x;
    };
    const auto paper = tipHistory(SolverMode::Paper), dynamic = tipHistory(SolverMode::Dynamic);
    const double final = paper.back();
    EXPECT_NEAR(dynamic.back(), final, 1e-6);
    const double dynamicPeak = *std::max_element(dynamic.begin(), dynamic.end());
    const double paperPeak = *std::max_element(paper.begin(), paper.end());
    EXPECT_GT(dynamicPeak, final * 1.05);  // inertia carries it past the equilibrium
    EXPECT_LT(paperPeak, final * 1.001);   // the relaxed quasi-static update approaches from below
}

TEST(DynamicMode, SwitchingModesKeepsTheShape) {
    World world = kelpInCurrent(SolverMode::Paper, 0.25);
    for (int k = 0; k < 400; ++k) world.step();
    const auto settled = test::allPositions(world);
    world.setSolverMode(SolverMode::Dynamic);
    world.step();
    const auto after = test::allPositions(world);
    for (std::size_t i = 0; i < settled.size(); ++i)
        EXPECT_NEAR(glm::length(settled[i] - after[i]), 0.0, 1e-6);
}

TEST(DynamicMode, SameBitsWithOneAndTwoThreads) {
    auto run = [](int threads) {
        WorldDesc desc = builders::paperBenchmark();
        desc.settings.solver.mode = SolverMode::Dynamic;
        desc.settings.solver.threads = threads;
        desc.fibers.resize(100);
        World world(desc);
        for (int k = 0; k < 20; ++k) world.step();
        return test::allPositions(world);
    };
    EXPECT_EQ(run(1), run(2));
}

TEST(Breaking, AFiberBreaksAboveItsThresholdAndThePieceDriftsWithTheFlow) {
    // The current is gentle for 2 s, then grows tenfold; the threshold sits at three times the
    // force the gentle current puts on the root.
    WorldDesc desc;
    desc.fibers.push_back(kelpBlade());
    desc.fibers.push_back(kelpBlade({0.5, 0, 0}));  // unbreakable
    Singularity flow = test::current({1, 0, 0}, 0.1);
    flow.phi = Track<double>({{0.0, 0.1}, {2.0, 0.1}, {3.0, 1.0}}, Interpolation::Linear);
    desc.field.singularities.push_back(flow);
    double gentle = 0.0;
    {
        World probe(desc);
        for (int k = 0; k < 40; ++k) probe.step();
        gentle = glm::length(probe.rootForce(0));
    }
    desc.fibers[0].breakingForce = 3.0 * gentle;
    World world(desc);
    std::vector<FiberBreak> breaks;
    for (int k = 0; k < 40; ++k) {
        const StepReport r = world.step();
        EXPECT_EQ(r.breaks.empty(), (r.flags & StepReport::kFiberBroke) == 0);
        breaks.insert(breaks.end(), r.breaks.begin(), r.breaks.end());
    }
    EXPECT_EQ(world.brokenAt(0), 12);  // whole under the gentle current
    for (int k = 0; k < 40; ++k) {
        const StepReport r = world.step();
        breaks.insert(breaks.end(), r.breaks.begin(), r.breaks.end());
    }
    ASSERT_EQ(breaks.size(), 1u);
    EXPECT_EQ(breaks[0].fiber, 0u);
    EXPECT_GT(breaks[0].time, 2.0);
    const int at = world.brokenAt(0);
    EXPECT_EQ(at, breaks[0].node);
    EXPECT_GE(at, 1);
    EXPECT_LT(at, 12);
    EXPECT_EQ(world.brokenAt(1), 12);
    // The piece drifts downstream: after more steps it has left the stump behind.
    const Vec3 before = world.nodePosition(0, at);
    for (int k = 0; k < 20; ++k) world.step();
    const Vec3 after = world.nodePosition(0, at);
    EXPECT_NEAR(after.x - before.x, 1.0 * 20 * 0.05, 1e-9);  // 1 m/s for 1 s
    // Both the stump and the piece keep their segment lengths; the root stays.
    EXPECT_LT(world.maxSegmentLengthError(), 1e-12);
    for (int i = at + 1; i < 12; ++i) {
        const double length = glm::length(world.nodePosition(0, i) - world.nodePosition(0, i - 1));
        EXPECT_NEAR(length, 0.05, 1e-12);
    }
    EXPECT_EQ(world.nodePosition(0, 0), Vec3(0, 0, 0));
}

TEST(StepReport, FlagsANonFiniteForceAndAClampedJoint) {
    WorldDesc desc;
    desc.fibers.push_back(kelpBlade());
    FiberDesc floppy = kelpBlade({1, 0, 0});
    floppy.stiffness = 1e-300;  // tan a = |F_T| / (k L) beyond every ceiling
    desc.fibers.push_back(floppy);
    desc.field.singularities.push_back(test::current({1, 0, 0}, 0.2));
    World world(desc);
    StepReport r = world.step();
    EXPECT_TRUE(r.flags & StepReport::kClampFired);
    EXPECT_FALSE(r.flags & StepReport::kNanGuarded);
    world.setExternalForce(0, 5, {std::nan(""), 0, 0});
    r = world.step();
    EXPECT_TRUE(r.flags & StepReport::kNanGuarded);
    EXPECT_GE(r.nanGuardCount, 1u);
    for (const Vec3& p : test::allPositions(world)) EXPECT_TRUE(std::isfinite(p.x + p.y + p.z));
    EXPECT_LT(world.maxSegmentLengthError(), 1e-12);
}

// ---- the sweep
// -----------------------------------------------------------------------------------

struct Sweep {
    std::mt19937_64 rng;
    explicit Sweep(std::uint64_t seed) : rng(seed) {}
    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
    double logUniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
    int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
    bool chance(double p) { return uniform(0, 1) < p; }
    Vec3 point(double scale) {
        return {uniform(-scale, scale), uniform(-scale, scale), uniform(0, 2 * scale)};
    }
};

// A random scene at the edges of what we expose.
WorldDesc extremeScene(Sweep& s, double& dt) {
    WorldDesc desc;
    desc.settings.solver.mode = s.chance(0.5) ? SolverMode::Paper : SolverMode::Dynamic;
    desc.settings.fluid.drag = s.chance(0.5) ? DragModel::Linear : DragModel::Quadratic;
    desc.settings.fluid.density = s.logUniform(1.0, 1e4);
    desc.settings.solver.relaxation = s.uniform(1e-3, 1.0);
    desc.settings.solver.substeps = s.integer(1, 4);
    desc.settings.solver.iterations = s.integer(1, 2);
    dt = s.logUniform(1e-6, 10.0);
    const double scale = s.logUniform(1e-3, 1e2);
    const int fibers = s.chance(0.05) ? 0 : s.integer(1, 3);
    for (int f = 0; f < fibers; ++f) {
        FiberDesc fiber;
        const int nodes =
            s.chance(0.1) ? s.integer(500, 1000) : static_cast<int>(s.logUniform(2, 60));
        Vec3 p = s.point(scale);
        for (int i = 0; i < nodes; ++i) {
            fiber.restNodes.push_back(p);
            p += Vec3{s.uniform(-0.5, 0.5), s.uniform(-0.5, 0.5), s.uniform(0.1, 1.0)} *
                 (scale / nodes * s.logUniform(0.1, 10));
            fiber.radii.push_back(s.logUniform(1e-5, 1.0) * scale);
        }
        fiber.stiffness = s.logUniform(1e-9, 1e12);
        fiber.exponent = s.uniform(0, 20);
        fiber.density = s.chance(0.5) ? 0.0 : s.logUniform(1.0, 1e4);
        if (s.chance(0.2)) fiber.breakingForce = s.logUniform(1e-9, 1e6);
        desc.fibers.push_back(std::move(fiber));
    }
    if (s.chance(0.25)) {  // a sea floor and a rock in the way
        TerrainParams tp;
        tp.sizeX = tp.sizeY = 4.0 * scale;
        tp.cellSize = scale / 10.0;
        tp.amplitude = 0.2 * scale;
        tp.wavelength = 2.0 * scale;
        tp.baseHeight = -0.3 * scale;
        desc.obstacles.terrain = makePerlinTerrain(tp);
        desc.obstacles.rocks.push_back(
            Rock{s.point(scale), s.logUniform(0.05, 0.5) * scale, 0.3, 1.5, 1});
    }
    if (s.chance(0.3)) {
        Carrier fish;
        std::vector<Key<Vec3>> keys;
        for (int k = 0; k < s.integer(1, 6); ++k) {
            // Out of order and duplicated times on purpose.
            keys.push_back({static_cast<double>(s.integer(0, 4)), s.point(scale)});
        }
        fish.path = Track<Vec3>(keys, static_cast<Interpolation>(s.integer(0, 2)),
                                static_cast<Extrapolation>(s.integer(0, 1)));
        desc.field.carriers.push_back(fish);
    }
    const int singularities = s.chance(0.05) ? 0 : s.integer(1, 6);
    for (int k = 0; k < singularities; ++k) {
        Singularity sing;
        sing.kind = static_cast<SingularityKind>(s.integer(0, 3));
        const double phi = s.logUniform(1e-12, 1e12) * (s.chance(0.3) ? -1.0 : 1.0);
        sing.phi = s.chance(0.2) ? Track<double>({{1.0, phi}, {0.0, -phi}, {1.0, phi * 0.5}},
                                                 Interpolation::Smooth)
                                 : Track<double>(phi);
        sing.phiMax = s.logUniform(1e-12, 1e12);
        // A centre exactly on a node, sometimes.
        if (!desc.fibers.empty() && s.chance(0.3)) {
            const FiberDesc& f = desc.fibers[0];
            sing.center =
                f.restNodes[static_cast<std::size_t>(s.integer(0, int(f.restNodes.size()) - 1))];
        } else {
            sing.center = s.point(scale);
        }
        sing.axis = Vec3{s.uniform(-1, 1), s.uniform(-1, 1), s.uniform(-1, 1)};
        if (!desc.field.carriers.empty() && sing.kind != SingularityKind::Directional &&
            s.chance(0.5)) {
            sing.carrier = 0;
        }
        if (sing.kind == SingularityKind::Directional) {
            sing.phi = Track<double>(s.logUniform(1e-6, 1e6));
            sing.waves.push_back(Wave{s.logUniform(1e-6, 1e6),
                                      s.logUniform(1e-3, 1e3),
                                      s.logUniform(1e-3, 1e3),
                                      {1, 0, 0},
                                      0});
            sing.altitude = AltitudeGrowth{0.0, s.uniform(-1, 1)};
            sing.sway = DirectionSway{{0, 0, 1}, s.uniform(-3, 3), s.logUniform(1e-2, 1e2), 0};
        }
        desc.field.singularities.push_back(std::move(sing));
    }
    return desc;
}

// Finite positions, fixed roots, lengths kept; returns a description of the first failure. In
// single precision a root is where its position rounded to float puts it, and a segment's length
// holds to float's precision at the segment's distance from the root, about 6e-8 (L_1 + ... +
// L_i) / L_i for segment i (6e-8 i for even segments), plus the few ulp by which its direction, a
// unit vector turned by its frame, both unit to a few ulp, misses unit length (measured: up to
// 6.5 ulp, 3.9e-7, on a segment next to the root).
std::string checkRun(std::uint64_t seed, Precision precision) {
    Sweep s(seed);
    double dt = 0.05;
    WorldDesc desc = extremeScene(s, dt);
    desc.settings.solver.precision = precision;
    const bool single = precision == Precision::Single;
    World world(desc);
    const int steps = s.integer(3, 12);
    for (int k = 0; k < steps; ++k) world.step(dt);
    double reachOverSegment = 1.0;  // largest (L_1 + ... + L_i) / L_i of any fiber
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        const std::vector<Vec3>& rest = desc.fibers[f].restNodes;
        double reach = 0.0;
        for (std::size_t i = 1; i < rest.size(); ++i) {
            const double length = glm::length(rest[i] - rest[i - 1]);
            reach += length;
            reachOverSegment = std::max(reachOverSegment, reach / length);
        }
        Vec3 restRoot = desc.fibers[f].restNodes[0];
        if (single) restRoot = Vec3(glm::vec3(restRoot));
        if (world.nodePosition(f, 0) != restRoot) return "the root moved";
        for (int i = 0; i < world.nodeCount(f); ++i) {
            const Vec3 p = world.nodePosition(f, i);
            if (!std::isfinite(p.x + p.y + p.z)) return "non-finite position";
        }
        const Vec3 root = world.rootForce(f);
        if (!std::isfinite(root.x + root.y + root.z)) return "non-finite root force";
        // A node that starts inside an obstacle (a root in a rock) is excused; one that ends inside
        // from outside is not.
        Vec3 outward;
        const Obstacles& obstacles = world.obstacles();
        if (!obstacles.empty() &&
            obstacles.signedDistance(desc.fibers[f].restNodes[0], outward) > 0.0) {
            for (int i = 1; i < std::min(world.nodeCount(f), world.brokenAt(f)); ++i) {
                // In float a node is where its position rounded to float puts it.
                if (obstacles.signedDistance(world.nodePosition(f, i), outward) <
                    -(single ? 5e-7 : 1e-9) * (1.0 + glm::length(world.nodePosition(f, i)))) {
                    return "node " + std::to_string(i) + " of fiber " + std::to_string(f) +
                           " inside an obstacle";
                }
            }
        }
    }
    const double error = world.maxSegmentLengthError();
    if (!(error < (single ? 6e-8 * (8.0 + 4.0 * reachOverSegment) : 1e-9))) {
        bool broken = false;
        for (FiberId f = 0; f < world.fiberCount(); ++f)
            broken = broken || world.brokenAt(f) < world.nodeCount(f);
        return "segment length error " + std::to_string(error) + (broken ? " (broken)" : "") +
               " mode " + std::to_string(int(desc.settings.solver.mode)) + " dt " +
               std::to_string(dt);
    }
    return {};
}

// A few hundred cases in CI; ANEMONE_SWEEP_CASES=10000 for the long run.
void sweep(Precision precision) {
    const char* env = std::getenv("ANEMONE_SWEEP_CASES");
    const int cases = env ? std::atoi(env) : 300;
    int failures = 0;
    for (int c = 0; c < cases; ++c) {
        const std::string problem =
            checkRun(static_cast<std::uint64_t>(c) * 7919u + 17u, precision);
        if (!problem.empty()) {
            ADD_FAILURE() << "case " << c << ": " << problem;
            if (++failures > 10) break;
        }
    }
    ::testing::Test::RecordProperty("cases", cases);
}

TEST(Sweep, RandomExtremeScenesStayFiniteAndKeepTheirLengths) {
    sweep(Precision::Double);
}

// The same sweep on the float fast path (decision 0007): it cannot explode either.
TEST(Sweep, RandomExtremeScenesStayFiniteAndKeepTheirLengthsInSinglePrecision) {
    sweep(Precision::Single);
}

// ---- long run
// --------------------------------------------------------------------------------------

long residentKiB() {
    std::ifstream statm("/proc/self/statm");
    long pages = 0, resident = 0;
    statm >> pages >> resident;
    return resident * 4;
}

TEST(LongRun, AMillionStepsKeepLengthsAndMemory) {
    WorldDesc desc;
    desc.fibers.push_back(kelpBlade());
    desc.fibers[0].restNodes.resize(3);
    desc.fibers[0].radii.resize(3);
    Singularity flow = test::current({1, 0, 0}, 0.3);
    flow.waves.push_back(Wave{0.2, 1.0, 3.0, {1, 0, 0}, 0.0});
    desc.field.singularities.push_back(flow);
    desc.settings.solver.threads = 1;
    World world(desc);
    for (int k = 0; k < 1000; ++k) world.step();
    const long before = residentKiB();
    double worst = 0.0;
    for (int k = 0; k < 1'000'000; ++k) {
        world.step();
        if (k % 1000 == 0) worst = std::max(worst, world.maxSegmentLengthError());
    }
    worst = std::max(worst, world.maxSegmentLengthError());
    EXPECT_LT(worst, 1e-6);
    EXPECT_LT(residentKiB() - before, 1024) << "resident memory grew";
    EXPECT_NEAR(world.time(), 0.05 * 1'001'000, 1e-3);
}

}  // namespace
}  // namespace anemone
