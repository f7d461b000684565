// The paper's solver (section 4, eq. 9-13, readings docs/paper-map.md#bend-angle to #root-segment,
// and #relaxation): closed forms for short chains and the physical properties every step must keep.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "test_scenes.hpp"

namespace anemone {
namespace {

using test::current;
using test::figure12Fiber;
using test::local;

// A straight vertical chain from the origin with the given segment lengths and radii.
FiberDesc chain(std::vector<double> lengths, std::vector<double> radii, double K, double n) {
    FiberDesc f;
    f.restNodes.push_back({0, 0, 0});
    for (double L : lengths) f.restNodes.push_back(f.restNodes.back() + Vec3{0, 0, L});
    f.radii = std::move(radii);
    f.stiffness = K;
    f.exponent = n;
    return f;
}

WorldDesc uniformField(double speed, double relaxation = 1.0) {
    WorldDesc desc = test::paperDensity();
    desc.settings.solver.relaxation =
        relaxation;  // 1 with no turn limit: the paper's literal update
    if (relaxation == 1.0) desc.settings.solver.maxJointTurn = std::numbers::pi;
    desc.field.singularities.push_back(current({1, 0, 0}, speed));
    return desc;
}

TEST(PaperSolver, TwoNodeFiberOneStepClosedForm) {
    // One segment: F = A V with A = 1/2 rho L r_1 (eq. 9), tan a = |F| / (k L), k = r_1^n K.
    const double L = 0.8, r0 = 0.05, r1 = 0.03, K = 40.0, n = 2.0, v = 0.6, rho = 1000.0;
    WorldDesc desc = uniformField(v);
    desc.fibers.push_back(chain({L}, {r0, r1}, K, n));
    World world(desc);
    world.step(0.05);
    const double A = 0.5 * rho * L * r1;
    const double alpha = std::atan(A * v / (std::pow(r1, n) * K * L));
    const Vec3 tip = world.nodePosition(0, 1);
    EXPECT_NEAR(tip.x, L * std::sin(alpha), 1e-14);
    EXPECT_NEAR(tip.y, 0.0, 1e-15);
    EXPECT_NEAR(tip.z, L * std::cos(alpha), 1e-14);
    // The root carries the drag at the root (A_0 = 1/2 rho L_1 r_0) plus the transmitted load.
    const Vec3 root = world.rootForce(0);
    EXPECT_NEAR(root.x, 0.5 * rho * L * r0 * v + A * v, 1e-12);
    EXPECT_NEAR(root.z, 0.0, 1e-12);
}

TEST(PaperSolver, ThreeNodeFiberOneStepClosedForm) {
    // Top: a2 = atan(A2 v / (k2 L2)). The moment M2 = L2 |F_T2| transmits F_M(N1) = (L2/L1) A2 v
    // along the flow (eq. 12), so F(N1) = A1 v + (L2/L1) A2 v (eq. 13); joint 2 is relative to
    // segment 1, so the top segment turns by a1 + a2.
    const double L1 = 0.5, L2 = 0.3, r0 = 0.04, r1 = 0.03, r2 = 0.02, K = 200.0, n = 2.5, v = 0.4;
    const double rho = 1000.0;
    WorldDesc desc = uniformField(v);
    desc.fibers.push_back(chain({L1, L2}, {r0, r1, r2}, K, n));
    World world(desc);
    world.step(0.05);
    const double A1 = 0.5 * rho * L1 * r1, A2 = 0.5 * rho * L2 * r2;
    const double a2 = std::atan(A2 * v / (std::pow(r2, n) * K * L2));
    const double a1 = std::atan((A1 * v + L2 / L1 * A2 * v) / (std::pow(r1, n) * K * L1));
    const Vec3 n1 = world.nodePosition(0, 1), n2 = world.nodePosition(0, 2);
    EXPECT_NEAR(n1.x, L1 * std::sin(a1), 1e-14);
    EXPECT_NEAR(n1.z, L1 * std::cos(a1), 1e-14);
    EXPECT_NEAR(n2.x, L1 * std::sin(a1) + L2 * std::sin(a1 + a2), 1e-14);
    EXPECT_NEAR(n2.z, L1 * std::cos(a1) + L2 * std::cos(a1 + a2), 1e-14);
    EXPECT_NEAR(world.transmittedMoment(0, 2), L2 * A2 * v, 1e-14);
}

TEST(PaperSolver, QuadraticDragOneStepClosedForm) {
    // eq. 6-8: F = 1/2 rho |V|^2 L 2 r C_D, C_D = 1.2 below Re = 5e5.
    const double L = 0.5, r = 0.01, K = 5e4, n = 2.0, v = 0.3, rho = 1000.0, mu = 1.15e-3;
    WorldDesc desc = uniformField(v);
    desc.settings.fluid.drag = DragModel::Quadratic;
    desc.fibers.push_back(chain({L}, {r, r}, K, n));
    World world(desc);
    world.step(0.05);
    const double reynolds = rho * v * 2 * r / mu;
    ASSERT_LT(reynolds, 5e5);
    const double force = 0.5 * rho * v * v * L * 2 * r * 1.2;
    const double alpha = std::atan(force / (r * r * K * L));
    EXPECT_NEAR(world.nodePosition(0, 1).x, L * std::sin(alpha), 1e-14);
}

TEST(PaperSolver, RelaxedIterationReachesTheFixedPointOfEquation10) {
    // In a steady perpendicular flow a single segment settles where tan a = F cos a / (k L): the
    // transverse part of the force balances the spring (docs/paper-map.md#bend-angle).
    const double L = 1.0, r = 0.05, K = 1.0, n = 1.0, v = 2.0;
    WorldDesc desc = uniformField(v, 0.5);
    desc.fibers.push_back(chain({L}, {r, r}, K, n));
    World world(desc);
    for (int k = 0; k < 400; ++k) world.step(0.05);
    const Vec3 tip = world.nodePosition(0, 1);
    const double alpha = std::atan2(tip.x, tip.z);
    const double F = 0.5 * 1000.0 * L * r * v, kL = r * K * L;
    EXPECT_NEAR(std::tan(alpha), F * std::cos(alpha) / kL, 1e-9);
}

TEST(PaperSolver, ALiteralUpdateThatFlipsIsReportedAndBacksOffUntilItSettles) {
    // docs/paper-map.md#units, #relaxation, #adaptive-relaxation: with F/(kL) large the
    // unrelaxed fixed-point iteration flips between two shapes. The solver sees the zig-zag,
    // reports it and cuts that fiber's relaxation until it converges.
    struct Run {
        double swing = 0.0;                // the last step's move, m
        std::uint64_t unsettledSteps = 0;  // steps whose report counted an unsettled fiber
        bool lastOk = false;
    };
    auto run = [](double relaxation) {
        WorldDesc desc = uniformField(2.0, relaxation);
        desc.fibers.push_back(chain({1.0}, {0.05, 0.05}, 0.2, 1.0));  // F/(kL) = 5000
        World world(desc);
        Run r;
        for (int k = 0; k < 300; ++k) {
            const StepReport report = world.step(0.05);
            r.unsettledSteps += report.unsettledCount > 0 ? 1 : 0;
            EXPECT_EQ(report.unsettledCount > 0, (report.flags & StepReport::kUnsettled) != 0);
        }
        const double before = world.nodePosition(0, 1).x;
        r.lastOk = world.step(0.05).ok();
        r.swing = std::abs(world.nodePosition(0, 1).x - before);
        return r;
    };
    const Run literal = run(1.0), relaxed = run(0.5);
    EXPECT_GT(literal.unsettledSteps, 0u);
    EXPECT_LT(literal.unsettledSteps, 10u);
    EXPECT_LT(literal.swing, 1e-10);
    EXPECT_TRUE(literal.lastOk);
    EXPECT_EQ(relaxed.unsettledSteps, 0u);
    EXPECT_LT(relaxed.swing, 1e-10);
}

TEST(PaperSolver, ASourceBendsTheFiberAwayAndAHoleTowardsIt) {
    for (SingularityKind kind : {SingularityKind::Source, SingularityKind::Hole}) {
        WorldDesc desc = test::paperDensity();
        desc.fibers.push_back(figure12Fiber());
        desc.field.singularities.push_back(local(kind, {60, 0, 80}, 1e4, 10.0));
        World world(desc);
        for (int k = 0; k < 100; ++k) world.step();
        const Vec3 tip = world.nodePosition(0, 21);
        if (kind == SingularityKind::Source) {
            EXPECT_LT(tip.x, -10.0);
        } else {
            EXPECT_GT(tip.x, 10.0);
        }
        EXPECT_NEAR(tip.y, 0.0, 1e-12);
    }
}

// Share of the total turning of the chain that happens in its top quarter.
double topQuarterShareOfBending(const World& world) {
    const int n = world.nodeCount(0);
    double total = 0.0, top = 0.0;
    Vec3 previous{0, 0, 1};
    for (int i = 1; i < n; ++i) {
        const Vec3 d = glm::normalize(world.nodePosition(0, i) - world.nodePosition(0, i - 1));
        const double turn = std::acos(std::clamp(glm::dot(d, previous), -1.0, 1.0));
        total += turn;
        if (i > 3 * (n - 1) / 4) top += turn;
        previous = d;
    }
    return top / total;
}

TEST(PaperSolver, LargerExponentBendsMoreLocally) {
    // Figure 10: the same fiber and field, n = 1, 2, 3, 20.
    std::vector<double> shares;
    for (double n : {1.0, 2.0, 3.0, 20.0}) {
        WorldDesc desc = test::paperDensity();
        // K scaled so that the top node has the same stiffness for every n.
        desc.fibers.push_back(figure12Fiber({0, 0, 0}, 2e5 / std::pow(1.09, n), n));
        desc.field.singularities.push_back(local(SingularityKind::Source, {40, 0, 80}, 1e4, 10.0));
        World world(desc);
        for (int k = 0; k < 100; ++k) world.step();
        shares.push_back(topQuarterShareOfBending(world));
    }
    for (std::size_t k = 1; k < shares.size(); ++k)
        EXPECT_GT(shares[k], shares[k - 1]) << "n index " << k;
    EXPECT_GT(shares.back(), 0.9);
}

TEST(PaperSolver, SegmentLengthsArePreservedOverTenThousandStepsInStrongFields) {
    WorldDesc desc = test::paperDensity();
    desc.fibers.push_back(
        figure12Fiber({0, 0, 0}, 1.0));  // the paper's K = 1: every joint saturates
    desc.fibers.push_back(figure12Fiber({10, 5, 0}, 1e4, 3.0));
    Singularity whirl = local(SingularityKind::Whirlwind, {20, 0, 60}, 1e6, 100.0);
    whirl.axis = Vec3{0.3, 0.2, 1.0};
    desc.field.singularities.push_back(whirl);
    Singularity source = local(SingularityKind::Source, {0, 0, 0}, 1e5, 50.0);
    source.center = Track<Vec3>({{0.0, {-50, 0, 50}}, {5.0, {50, 20, 90}}, {10.0, {-50, 0, 50}}},
                                Interpolation::Smooth, Extrapolation::Loop);
    desc.field.singularities.push_back(source);
    Singularity flow = current({1, 1, 0}, 20.0);
    flow.waves.push_back(Wave{15.0, 50.0, 3.0, {1, 0, 0}, 0.0});
    desc.field.singularities.push_back(flow);
    World world(desc);
    double worst = 0.0;
    for (int k = 0; k < 10000; ++k) {
        world.step();
        if (k % 50 == 0) worst = std::max(worst, world.maxSegmentLengthError());
    }
    worst = std::max(worst, world.maxSegmentLengthError());
    EXPECT_LT(worst, 1e-9);
    // The root never moved.
    EXPECT_EQ(world.nodePosition(0, 0), Vec3(0, 0, 0));
    EXPECT_EQ(world.nodePosition(1, 0), Vec3(10, 5, 0));
}

TEST(PaperSolver, AFiberAtRestInAZeroFieldNeverMoves) {
    WorldDesc desc = test::paperDensity();
    FiberDesc curved;
    curved.restNodes = {{0, 0, 0}, {0.1, 0, 1}, {0.4, 0.1, 1.9}, {0.9, 0.3, 2.6}};
    curved.radii = {0.05, 0.04, 0.03, 0.02};
    desc.fibers.push_back(curved);
    desc.fibers.push_back(figure12Fiber({3, 0, 0}));
    World world(desc);
    const auto before = test::allPositions(world);
    for (int k = 0; k < 200; ++k) world.step();
    EXPECT_EQ(test::allPositions(world), before);
}

TEST(PaperSolver, ASourceOnTheFibersAxisDoesNotBendIt) {
    WorldDesc desc = test::paperDensity();
    desc.fibers.push_back(figure12Fiber());
    desc.field.singularities.push_back(local(SingularityKind::Source, {0, 0, -20}, 1e4, 10.0));
    desc.field.singularities.push_back(local(SingularityKind::Hole, {0, 0, 150}, 1e4, 10.0));
    World world(desc);
    for (int k = 0; k < 100; ++k) world.step();
    for (int i = 0; i < 22; ++i) {
        const Vec3 p = world.nodePosition(0, i);
        EXPECT_EQ(p.x, 0.0);
        EXPECT_EQ(p.y, 0.0);
        EXPECT_NEAR(p.z, 5.0 * i, 1e-12);
    }
}

TEST(PaperSolver, AFiberReturnsToItsCurvedRestShapeWhenTheFlowStops) {
    // docs/paper-map.md#bend-angle: the bend is a spring with a rest state, not an accumulated
    // turn.
    WorldDesc desc = test::paperDensity();
    FiberDesc curved;
    curved.restNodes = {{0, 0, 0}, {0.1, 0, 1}, {0.4, 0.1, 1.9}, {0.9, 0.3, 2.6}, {1.5, 0.6, 3.0}};
    curved.radii = {0.05, 0.045, 0.04, 0.035, 0.03};
    curved.stiffness = 2e4;
    desc.fibers.push_back(curved);
    Singularity flow = current({0, 1, 0}, 1.0);
    flow.phi = Track<double>({{0.0, 1.0}, {5.0, 1.0}, {5.05, 0.0}}, Interpolation::Linear);
    desc.field.singularities.push_back(flow);
    World world(desc);
    for (int k = 0; k < 100; ++k) world.step();
    EXPECT_GT(glm::length(world.nodePosition(0, 4) - curved.restNodes[4]), 0.1);  // bent
    for (int k = 0; k < 200; ++k) world.step();
    for (int i = 0; i < 5; ++i) {
        EXPECT_NEAR(
            glm::length(world.nodePosition(0, i) - curved.restNodes[static_cast<std::size_t>(i)]),
            0.0, 1e-9);
    }
}

TEST(PaperSolver, AnExternalForceBendsLikeADragForce) {
    const double L = 1.0, r = 0.05, K = 10.0, force = 0.2;
    WorldDesc desc = test::paperDensity();
    desc.settings.solver.relaxation = 1.0;
    desc.settings.solver.maxJointTurn = std::numbers::pi;
    desc.fibers.push_back(chain({L}, {r, r}, K, 1.0));
    World world(desc);
    world.setExternalForce(0, 1, {0, force, 0});
    world.step();
    const double alpha = std::atan(force / (r * K * L));
    EXPECT_NEAR(world.nodePosition(0, 1).y, L * std::sin(alpha), 1e-14);
    world.clearExternalForces();
    for (int k = 0; k < 10; ++k) world.step();
    EXPECT_NEAR(world.nodePosition(0, 1).y, 0.0, 1e-14);
}

}  // namespace
}  // namespace anemone
