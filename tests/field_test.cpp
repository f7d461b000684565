// The flow field (paper section 2, eq. 1-5): exact values, the properties the paper relies on,
// and finiteness everywhere.
#include <anemone/field.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "field/snapshot.hpp"
#include "test_scenes.hpp"

namespace anemone {
namespace {

constexpr double kTight = 1e-15;

using test::local;

TEST(Field, SourceMatchesHandComputedValue) {
    // C = 0, p = (3, 4, 0): d = 5, Phi/Phi_max = 0.5, |V| = 2 / 25.5, direction (0.6, 0.8, 0).
    const Vec3 v = sourceVelocity({3, 4, 0}, {0, 0, 0}, 2.0, 4.0);
    EXPECT_NEAR(v.x, 0.047058823529411764, kTight);
    EXPECT_NEAR(v.y, 0.06274509803921569, kTight);
    EXPECT_EQ(v.z, 0.0);
}

TEST(Field, SourceTendsToPhiMaxAtTheCentreAndPhiOverDSquaredFarAway) {
    const double phi = 3.0, phiMax = 0.7;
    EXPECT_NEAR(glm::length(sourceVelocity({1e-9, 0, 0}, {0, 0, 0}, phi, phiMax)), phiMax, 1e-12);
    const double d = 1e4;
    EXPECT_NEAR(glm::length(sourceVelocity({0, d, 0}, {0, 0, 0}, phi, phiMax)) * d * d, phi, 1e-6);
}

TEST(Field, HoleIsTheNegatedSource) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-5, 5);
    for (int k = 0; k < 100; ++k) {
        const Vec3 p{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
        EXPECT_EQ(holeVelocity(p, c, 2.5, 1.5), -sourceVelocity(p, c, 2.5, 1.5));
        // docs/paper-map.md#negative-phi: a negative Phi is exactly the reversed field.
        EXPECT_EQ(sourceVelocity(p, c, -2.5, 1.5), holeVelocity(p, c, 2.5, 1.5));
    }
    // Through a snapshot too.
    FlowField field;
    field.singularities.push_back(local(SingularityKind::Source, {1, 2, 3}, 2.0, 3.0));
    FlowField hole;
    hole.singularities.push_back(local(SingularityKind::Hole, {1, 2, 3}, 2.0, 3.0));
    EXPECT_EQ(hole.velocityAt({0.5, -1, 2}, 0.0), -field.velocityAt({0.5, -1, 2}, 0.0));
}

TEST(Field, WhirlwindMatchesHandComputedValue) {
    // C = (1,1,1), R = (0,0,2), p - C = (3,0,4): d^2 = 25, Cp x R = (0,-6,0), |V| = 10 / (2 + 25).
    const Vec3 v = whirlwindVelocity({4, 1, 5}, {1, 1, 1}, {0, 0, 2}, 10.0, 5.0);
    EXPECT_NEAR(v.x, 0.0, kTight);
    EXPECT_NEAR(v.y, -0.37037037037037035, kTight);
    EXPECT_NEAR(v.z, 0.0, kTight);
}

TEST(Field, WhirlwindTurnsClockwiseSeenFromTheAxisTip) {
    // Axis +z, point on +x: velocity towards -y, i.e. clockwise seen from above (the paper's "+").
    const Vec3 v = whirlwindVelocity({1, 0, 0}, {0, 0, 0}, {0, 0, 1}, 1.0, 1.0);
    EXPECT_LT(v.y, 0.0);
}

TEST(Field, WhirlwindIsOrthogonalToCpAndToTheAxis) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-3, 3);
    for (int k = 0; k < 200; ++k) {
        const Vec3 p{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
        const Vec3 axis = glm::normalize(Vec3{u(rng), u(rng), u(rng)});
        const Vec3 v = whirlwindVelocity(p, c, axis, 4.0, 2.0);
        const double scale = glm::length(v) * glm::length(p - c);
        EXPECT_NEAR(glm::dot(v, p - c), 0.0, 1e-13 * scale);
        EXPECT_NEAR(glm::dot(v, axis), 0.0, 1e-13 * glm::length(v));
    }
}

TEST(Field, DirectionalWithWaveAltitudeAndSwayMatchesHandComputedValue) {
    FlowField field;
    Singularity d;
    d.kind = SingularityKind::Directional;
    d.axis = Vec3{0, 3, 4};  // normalised to (0, 0.6, 0.8)
    d.phi = 0.5;
    d.waves.push_back(Wave{0.2, 4.0, 2.0, Vec3{1, 0, 0}, 0.0});  // k = pi/2 along x, omega = pi
    d.altitude = AltitudeGrowth{0.0, 0.1};
    field.singularities.push_back(d);
    // p = (1, 0, 2), t = 0.25: phase pi/2 - pi/4 = pi/4; intensity (0.5 + 0.2 cos(pi/4)) * 1.2.
    const Vec3 v = field.velocityAt({1, 0, 2}, 0.25);
    EXPECT_NEAR(v.x, 0.0, kTight);
    EXPECT_NEAR(v.y, 0.46182337649086286, 1e-15);
    EXPECT_NEAR(v.z, 0.6157645019878171, 1e-15);
    // Below the altitude where the growth factor reaches zero the current stops.
    EXPECT_EQ(field.velocityAt({1, 0, -20}, 0.25), Vec3(0, 0, 0));

    // Sway: (1,0,0) turned about z by (pi/2) sin(2 pi t / 4) = pi/2 at t = 1.
    FlowField swaying;
    Singularity s;
    s.kind = SingularityKind::Directional;
    s.axis = Vec3{1, 0, 0};
    s.phi = 2.0;
    s.sway = DirectionSway{Vec3{0, 0, 1}, std::numbers::pi / 2, 4.0, 0.0};
    swaying.singularities.push_back(s);
    const Vec3 w = swaying.velocityAt({5, 5, 5}, 1.0);
    EXPECT_NEAR(w.x, 0.0, 1e-15);
    EXPECT_NEAR(w.y, 2.0, 1e-15);
}

// The waves' cosine is a vectorised one (src/core/cosine.hpp); it must agree with libm to about
// an ulp over phases from a fraction of a radian to beyond its reduction range (then libm).
TEST(Field, WaveCosineAgreesWithLibmOverEveryPhase) {
    FlowField field;
    Singularity d;
    d.kind = SingularityKind::Directional;
    d.axis = Vec3{1, 0, 0};
    d.phi = 0.0;
    d.waves.push_back(Wave{1.0, 0.0, 2.0 * std::numbers::pi, Vec3{1, 0, 0}, 0.0});  // omega = 1
    field.singularities.push_back(d);
    double worst = 0.0;
    for (double t : {0.0, 1e-9, 0.3, 0.785398, 1.5707963, 3.14159, 10.0, 123.456, 1e4, 98765.4321,
                     999999.0, 1e6 + 0.5, 3e7, 1e12}) {
        for (int k = 0; k < 200; ++k) {
            const double time = t + k * 0.0137;
            // intensity = cos(-omega t) along x
            const double v = field.velocityAt({0, 0, 0}, time).x;
            worst = std::max(worst, std::abs(v - std::cos(-time)));
        }
    }
    EXPECT_LT(worst, 4e-16);
}

TEST(Field, EqualSourcesCancelAtTheirMidpoint) {
    FlowField field;
    field.singularities.push_back(local(SingularityKind::Source, {-1.5, 0.25, 2}, 7.0, 3.0));
    field.singularities.push_back(local(SingularityKind::Source, {1.5, 0.25, 2}, 7.0, 3.0));
    EXPECT_EQ(field.velocityAt({0, 0.25, 2}, 0.0), Vec3(0, 0, 0));
    // On the mid-plane the normal component cancels: a wall of fluid (paper section 2.1).
    for (double y : {-2.0, 0.0, 1.0, 5.0}) {
        EXPECT_NEAR(field.velocityAt({0, y, 3}, 0.0).x, 0.0, 1e-16);
    }
}

TEST(Field, SuperpositionIsTheSumOfEachSingularity) {
    FlowField all;
    all.singularities.push_back(local(SingularityKind::Source, {0, 0, 1}, 2.0, 1.0));
    all.singularities.push_back(local(SingularityKind::Hole, {1, 0, 0}, 1.0, 2.0));
    Singularity w = local(SingularityKind::Whirlwind, {0, 1, 0}, 3.0, 1.5);
    w.axis = Vec3{1, 1, 0};
    all.singularities.push_back(w);
    Singularity d;
    d.kind = SingularityKind::Directional;
    d.axis = Vec3{0, 0, 1};
    d.phi = 0.3;
    all.singularities.push_back(d);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-2, 2);
    for (int k = 0; k < 50; ++k) {
        const Vec3 p{u(rng), u(rng), u(rng)};
        Vec3 sum{0, 0, 0};
        for (const Singularity& s : all.singularities) {
            FlowField one;
            one.singularities.push_back(s);
            sum += one.velocityAt(p, 0.0);
        }
        const Vec3 total = all.velocityAt(p, 0.0);
        EXPECT_NEAR(glm::length(total - sum), 0.0, 1e-14 * (1.0 + glm::length(sum)));
    }
}

TEST(Field, FiniteAtCentresAndAxesAndBoundedByPhiMax) {
    const Vec3 c{0.3, -0.2, 0.1};
    EXPECT_EQ(sourceVelocity(c, c, 5.0, 2.0), Vec3(0, 0, 0));
    EXPECT_EQ(whirlwindVelocity(c, c, {0, 0, 1}, 5.0, 2.0), Vec3(0, 0, 0));
    EXPECT_EQ(whirlwindVelocity(c + Vec3{0, 0, 3}, c, {0, 0, 1}, 5.0, 2.0), Vec3(0, 0, 0));
    EXPECT_EQ(sourceVelocity(c, c, 0.0, 2.0), Vec3(0, 0, 0));  // Phi = 0 at the centre: 0/0 guarded
    for (double offset : {1e-300, 1e-160, 1e-100, 1e-20, 1e-8, 1e-3}) {
        for (double phi : {1e-12, 1.0, 1e12}) {
            const Vec3 s = sourceVelocity(c + Vec3{offset, 0, 0}, c, phi, 2.0);
            const Vec3 w = whirlwindVelocity(c + Vec3{offset, offset, 0}, c, {0, 0, 1}, phi, 2.0);
            EXPECT_TRUE(std::isfinite(s.x) && std::isfinite(w.x) && std::isfinite(w.y));
            EXPECT_LE(glm::length(s), 2.0 * (1 + 1e-12));
            EXPECT_LE(glm::length(w), 2.0 * (1 + 1e-12));
        }
    }
}

TEST(Field, KeyFramingPhiThroughZeroMorphsASourceIntoAHole) {
    FlowField field;
    Singularity s = local(SingularityKind::Source, {0, 0, 0}, 1.0, 2.0);
    s.phi = Track<double>({{0.0, 1.0}, {2.0, -1.0}}, Interpolation::Linear);
    field.singularities.push_back(s);
    const Vec3 p{0.5, 0, 0};
    EXPECT_GT(field.velocityAt(p, 0.0).x, 0.0);  // repulsive
    EXPECT_EQ(field.velocityAt(p, 1.0), Vec3(0, 0, 0));
    EXPECT_LT(field.velocityAt(p, 2.0).x, 0.0);  // attractive
    EXPECT_EQ(field.velocityAt(p, 2.0), holeVelocity(p, {0, 0, 0}, 1.0, 2.0));
}

TEST(Field, SingularityRidesOnItsCarrierAtAnOffsetInTheCarriersFrame) {
    FlowField field;
    Carrier fish;
    fish.path = Track<Vec3>({{0.0, {0, 0, 1}}, {2.0, {0, 4, 1}}}, Interpolation::Linear);  // +y
    field.carriers.push_back(fish);
    Singularity s = local(SingularityKind::Hole, {0.5, 0, 0.1}, 1.0, 1.0);  // 0.5 ahead, 0.1 up
    s.carrier = 0;
    field.singularities.push_back(s);
    const CarrierPose pose = field.carrierPose(0, 1.0);
    EXPECT_NEAR(glm::length(pose.forward - Vec3{0, 1, 0}), 0.0, 1e-15);
    EXPECT_NEAR(glm::length(pose.up - Vec3{0, 0, 1}), 0.0, 1e-15);
    const Vec3 c = field.centerAt(0, 1.0);
    EXPECT_NEAR(glm::length(c - Vec3{0, 2.5, 1.1}), 0.0, 1e-14);
    // The snapshot uses the carried centre.
    const FieldSnapshot snap = field.snapshot(1.0);
    const detail::RadialSingularities& radial = snap.data().radial;
    ASSERT_EQ(radial.size(), 1u);
    EXPECT_NEAR(radial.y[0], 2.5, 1e-14);
    EXPECT_LT(radial.phi[0], 0.0);  // a Hole is stored negated
}

TEST(Field, StillCarrierKeepsAHeading) {
    FlowField field;
    Carrier still;
    still.path = Vec3{1, 2, 3};
    field.carriers.push_back(still);
    const CarrierPose pose = field.carrierPose(0, 5.0);
    EXPECT_EQ(pose.position, Vec3(1, 2, 3));
    EXPECT_NEAR(glm::length(pose.forward), 1.0, 1e-15);
    EXPECT_NEAR(glm::dot(pose.forward, pose.up), 0.0, 1e-15);
}

TEST(Field, SampleLanesAgreesWithTheOnePointFunctions) {
    FlowField field;
    field.singularities.push_back(local(SingularityKind::Source, {0, 0, 1}, 2.0, 1.0));
    Singularity w = local(SingularityKind::Whirlwind, {0, 1, 0}, 3.0, 1.5);
    w.axis = Vec3{0, 0, 1};
    field.singularities.push_back(w);
    const Vec3 p{0.3, 0.7, -0.4};
    const Vec3 expected = sourceVelocity(p, {0, 0, 1}, 2.0, 1.0) +
                          whirlwindVelocity(p, {0, 1, 0}, {0, 0, 1}, 3.0, 1.5);
    EXPECT_NEAR(glm::length(field.velocityAt(p, 0.0) - expected), 0.0, 1e-15);
}

}  // namespace
}  // namespace anemone
