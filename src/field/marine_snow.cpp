// Marine snow: tracers advected by RK4 through field snapshots, in a periodic box.
#include <anemone/marine_snow.hpp>

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "../model/random.hpp"

namespace anemone {
namespace {

// The same place, brought back into [lo, hi) on every axis.
Vec3 wrapIntoBox(Vec3 p, Vec3 lo, Vec3 hi) {
    for (int a = 0; a < 3; ++a) {
        const double size = hi[a] - lo[a];
        double x = std::fmod(p[a] - lo[a], size);
        if (x < 0.0) x += size;
        p[a] = lo[a] + x;
    }
    return p;
}

}  // namespace

MarineSnow::MarineSnow(const MarineSnowSettings& settings, double time) : settings_(settings) {
    for (int a = 0; a < 3; ++a) {
        const double size = settings.boxMax[a] - settings.boxMin[a];
        if (!(size > 0.0) || !std::isfinite(size))
            throw std::invalid_argument("anemone::MarineSnow: the box must have a finite size");
    }
    spread(time);
}

void MarineSnow::spread(double time) {
    detail::Random random(settings_.seed);
    positions_.resize(settings_.count);
    for (Vec3& p : positions_) {
        for (int a = 0; a < 3; ++a) p[a] = random.uniform(settings_.boxMin[a], settings_.boxMax[a]);
    }
    time_ = time;
}

void MarineSnow::advanceTo(const FlowField& field, double time, double maxStep) {
    if (!std::isfinite(time)) return;
    if (time < time_) spread(time);
    const double span = time - time_;
    if (span <= 0.0) return;
    const double steps = std::ceil(span / std::max(maxStep, 1e-6) - 1e-9);
    const double h = span / std::max(steps, 1.0);
    for (double k = 0; k < steps; ++k) step(field, h);
    time_ = time;
}

void MarineSnow::step(const FlowField& field, double h) {
    field.snapshot(time_, start_);
    field.snapshot(time_ + 0.5 * h, middle_);
    field.snapshot(time_ + h, end_);
    for (Vec3& speck : positions_) {
        const Vec3 p = speck;
        const Vec3 k1 = sampleVelocity(start_, p);
        const Vec3 k2 = sampleVelocity(middle_, p + 0.5 * h * k1);
        const Vec3 k3 = sampleVelocity(middle_, p + 0.5 * h * k2);
        const Vec3 k4 = sampleVelocity(end_, p + h * k3);
        const Vec3 next = p + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        // A speck the field flings to infinity (at a singularity's centre) stays where it was.
        if (std::isfinite(next.x + next.y + next.z))
            speck = wrapIntoBox(next, settings_.boxMin, settings_.boxMax);
    }
    time_ += h;
}

MarineSnowSettings marineSnowAround(const World& world, std::size_t count, std::uint64_t seed) {
    // What the flow is seen around: the fibers, and where the fish and the singularities go.
    std::vector<Vec3> points(world.totalNodeCount());
    world.copyAllNodePositions(points);
    const FlowField& field = world.field();
    const double length = field.animationLength();
    for (int k = 0; k <= 32; ++k) {
        const double t = length * k / 32.0;
        for (std::size_t c = 0; c < field.carriers.size(); ++c)
            points.push_back(field.carrierPose(c, t).position);
        for (std::size_t i = 0; i < field.singularities.size(); ++i) {
            if (field.singularities[i].kind != SingularityKind::Directional)
                points.push_back(field.centerAt(i, t));
        }
    }
    Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const Vec3& p : points) {
        if (!std::isfinite(p.x + p.y + p.z)) continue;
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    if (!(lo.x <= hi.x)) lo = hi = Vec3(0.0);
    const Vec3 pad = glm::max(0.25 * (hi - lo), Vec3(std::max(0.1 * glm::length(hi - lo), 0.05)));
    MarineSnowSettings settings;
    settings.count = count;
    settings.seed = seed;
    settings.boxMin = lo - pad;
    settings.boxMin.z = lo.z;
    settings.boxMax = hi + pad;
    return settings;
}

}  // namespace anemone
