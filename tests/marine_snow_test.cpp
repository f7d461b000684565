// Marine snow: the specks follow the field's streamlines, stay in their box, and repeat.
#include <anemone/marine_snow.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <cmath>

#include "test_scenes.hpp"

namespace anemone {
namespace {

// A field that changes in space and in time: a Source, a Whirlwind, a Hole riding a fish that
// swims across, and a current.
FlowField busyField() {
    FlowField field;
    field.singularities.push_back(test::local(SingularityKind::Source, {-0.4, 0, 0.3}, 0.004, 0.3));
    Singularity whirl = test::local(SingularityKind::Whirlwind, {0.3, 0.2, 0.2}, 0.01, 0.4);
    whirl.axis.set(Vec3(0, 0, 1));
    field.singularities.push_back(whirl);
    Carrier fish;
    fish.name = "fish";
    fish.path = Track<Vec3>({{0.0, Vec3(-1, -0.3, 0.4)}, {4.0, Vec3(1, 0.3, 0.4)}});
    field.carriers.push_back(fish);
    Singularity hole = test::local(SingularityKind::Hole, {0, 0, 0}, 0.003, 0.3);
    hole.carrier = 0;
    field.singularities.push_back(hole);
    field.singularities.push_back(test::current({1, 0.2, 0}, 0.03));
    return field;
}

// The reference: the same ODE integrated by a route of its own, FlowField::velocityAt (which
// evaluates every track itself, no snapshot) with RK4 steps fifty times as fine. `closest` is
// how near the path came to a local singularity's centre, in its core radii sqrt(|Phi| /
// Phi_max): within a couple of them the direction of V turns round over a short distance.
Vec3 streamline(const FlowField& field, Vec3 p, double from, double to, int steps,
                double& closest) {
    const double h = (to - from) / steps;
    closest = 1e300;
    for (int k = 0; k < steps; ++k) {
        const double t = from + k * h;
        for (std::size_t s = 0; s < field.singularities.size(); ++s) {
            const Singularity& singularity = field.singularities[s];
            if (singularity.kind == SingularityKind::Directional) continue;
            const double core =
                std::sqrt(std::abs(singularity.phi.at(t)) / singularity.phiMax.at(t));
            closest = std::min(closest, glm::length(p - field.centerAt(s, t)) / core);
        }
        const Vec3 k1 = field.velocityAt(p, t);
        const Vec3 k2 = field.velocityAt(p + 0.5 * h * k1, t + 0.5 * h);
        const Vec3 k3 = field.velocityAt(p + 0.5 * h * k2, t + 0.5 * h);
        const Vec3 k4 = field.velocityAt(p + h * k3, t + h);
        p += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return p;
}

TEST(MarineSnow, SpecksFollowTheFieldsStreamlines) {
    const FlowField field = busyField();
    MarineSnowSettings settings;
    settings.count = 300;
    settings.boxMin = {-1, -1, 0};
    settings.boxMax = {1, 1, 1};
    MarineSnow snow(settings);
    const std::vector<Vec3> start(snow.positions().begin(), snow.positions().end());
    // 3 s in the frame steps of a 20 frames/s render.
    for (int frame = 1; frame <= 60; ++frame) snow.advanceTo(field, frame * 0.05);
    int compared = 0;
    double worst = 0.0, travelled = 0.0;
    for (std::size_t i = 0; i < start.size(); ++i) {
        double closest = 0.0;
        const Vec3 expected = streamline(field, start[i], 0.0, 3.0, 3000, closest);
        // Only the specks whose streamline stays in the box (the others were wrapped) and
        // keeps two core radii from every centre: near one, where the Hole gathers specks, a
        // path depends on any error at all, the reference's included.
        if (glm::any(glm::lessThan(expected, settings.boxMin)) ||
            glm::any(glm::greaterThan(expected, settings.boxMax)) || closest < 2.0)
            continue;
        ++compared;
        worst = std::max(worst, glm::length(Vec3(snow.positions()[i]) - expected));
        travelled = std::max(travelled, glm::length(expected - start[i]));
    }
    // One call over the whole span takes the same steps.
    MarineSnow once(settings);
    once.advanceTo(field, 3.0);
    for (std::size_t i = 0; i < start.size(); ++i)
        EXPECT_LT(glm::length(once.positions()[i] - snow.positions()[i]), 1e-12);
    ASSERT_GT(compared, 150);
    EXPECT_GT(travelled, 0.05);  // the field moved them: the comparison means something
    EXPECT_LT(worst, 1e-6) << "worst distance to the streamline, m, over " << compared << " specks";
}

TEST(MarineSnow, SpecksStayInTheirBoxAndAreNotLost) {
    FlowField field;
    field.singularities.push_back(test::current({1, 0, 0}, 0.5));  // 0.5 m/s through a 1 m box
    MarineSnowSettings settings;
    settings.count = 1000;
    settings.boxMin = {0, 0, 0};
    settings.boxMax = {1, 1, 1};
    MarineSnow snow(settings);
    for (int frame = 1; frame <= 100; ++frame) snow.advanceTo(field, frame * 0.05);
    ASSERT_EQ(snow.positions().size(), 1000u);
    double meanX = 0.0;
    for (const Vec3& p : snow.positions()) {
        EXPECT_TRUE(p.x >= 0.0 && p.x < 1.0 && p.y >= 0.0 && p.y < 1.0 && p.z >= 0.0 && p.z < 1.0);
        meanX += p.x / 1000.0;
    }
    EXPECT_NEAR(meanX, 0.5, 0.05);  // still evenly spread along the flow
}

// Specks within `radius` of `centre`.
int specksNear(const MarineSnow& snow, Vec3 centre, double radius) {
    int n = 0;
    for (const Vec3& p : snow.positions()) n += glm::length(p - centre) < radius;
    return n;
}

TEST(MarineSnow, ASourceEmptiesItsSurroundingsAndAHoleGathersSpecks) {
    for (const SingularityKind kind : {SingularityKind::Source, SingularityKind::Hole}) {
        FlowField field;
        field.singularities.push_back(test::local(kind, {0, 0, 0.5}, 0.01, 0.5));
        MarineSnowSettings settings;
        settings.count = 20000;
        MarineSnow snow(settings);
        const int before = specksNear(snow, {0, 0, 0.5}, 0.2);
        snow.advanceTo(field, 2.0);
        const int after = specksNear(snow, {0, 0, 0.5}, 0.2);
        if (kind == SingularityKind::Source) {
            EXPECT_LT(after, before / 4) << before << " specks before, " << after << " after";
        } else {
            EXPECT_GT(after, 2 * before) << before << " specks before, " << after << " after";
        }
    }
}

TEST(MarineSnow, RepeatsAndStartsOverWhenTimeGoesBack) {
    const FlowField field = busyField();
    MarineSnowSettings settings;
    settings.count = 100;
    MarineSnow a(settings), b(settings);
    for (int frame = 1; frame <= 20; ++frame) a.advanceTo(field, frame * 0.05);
    b.advanceTo(field, 0.5);
    b.advanceTo(field, 0.0);  // back: the initial spread again
    for (int frame = 1; frame <= 20; ++frame) b.advanceTo(field, frame * 0.05);
    for (std::size_t i = 0; i < 100; ++i) EXPECT_EQ(a.positions()[i], b.positions()[i]);
}

TEST(MarineSnow, RefusesABoxWithNoSize) {
    MarineSnowSettings settings;
    settings.boxMax = settings.boxMin;
    EXPECT_THROW(MarineSnow{settings}, std::invalid_argument);
}

}  // namespace
}  // namespace anemone
