// Marine snow: specks drifting in the water, carried by the same analytic field as the fibers,
// so that a picture shows the flow itself (around a fish, into a Hole, round a Whirlwind). The
// specks are tracers: they follow the field's streamlines and push nothing.
#pragma once

#include <anemone/field.hpp>
#include <anemone/world.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace anemone {

struct MarineSnowSettings {
    std::size_t count = 20000;
    /// The box the specks live in, m. One that leaves it comes back in at the opposite face
    /// (the box is periodic), so the box stays evenly filled whatever the flow.
    Vec3 boxMin{-1, -1, 0}, boxMax{1, 1, 1};
    std::uint64_t seed = 1;
};

class MarineSnow {
public:
    /// `count` specks spread uniformly over the box, at time `time`.
    MarineSnow(const MarineSnowSettings& settings, double time = 0.0);

    /// Carries every speck along V(p, t) from the current time to `time`, in steps of at most
    /// `maxStep` s of the classical fourth-order Runge-Kutta scheme (each over snapshots of the
    /// field at the step's start, middle and end). A time before the current one starts the
    /// drift over from the initial spread, at that time.
    void advanceTo(const FlowField& field, double time, double maxStep = kDefaultMaxStep);

    /// A frame at 20 frames/s; specks then keep within 1e-7 m of their streamlines over
    /// seconds away from the singularities' cores (tests/marine_snow_test.cpp).
    static constexpr double kDefaultMaxStep = 0.05;

    [[nodiscard]] std::span<const Vec3> positions() const { return positions_; }
    [[nodiscard]] double time() const { return time_; }
    [[nodiscard]] const MarineSnowSettings& settings() const { return settings_; }

private:
    void spread(double time);
    void step(const FlowField& field, double h);

    MarineSnowSettings settings_;
    std::vector<Vec3> positions_;
    FieldSnapshot start_, middle_, end_;
    double time_ = 0.0;
};

/// `count` specks around a world's fibers as they are now and everywhere its fish and local
/// singularities go: their box padded by a quarter of its extent each way (at least a tenth of
/// its diagonal), standing on the lowest of them (the floor, usually).
[[nodiscard]] MarineSnowSettings marineSnowAround(const World& world, std::size_t count,
                                                  std::uint64_t seed = 1);

}  // namespace anemone
