// The loop every animated export shares (anemone/export.hpp).
#include <anemone/export.hpp>

#include <algorithm>
#include <cmath>

namespace anemone {

KeySchedule keySchedule(double duration, double fps, double timeStep) {
    KeySchedule schedule;
    schedule.timeStep = timeStep;
    schedule.stepsPerKey = std::max<long long>(1, std::llround(1.0 / (fps * timeStep)));
    schedule.keyCount = std::max<long long>(2, std::llround(duration / schedule.keyInterval()) + 1);
    return schedule;
}

bool exportAnimation(World& world, AnimationExporter& exporter, const KeySchedule& schedule,
                     const std::filesystem::path& path, std::string& error) {
    exporter.begin(world, schedule);
    for (long long k = 0; k < schedule.keyCount; ++k) {
        if (k > 0) {
            for (long long s = 0; s < schedule.stepsPerKey; ++s) world.step(schedule.timeStep);
        }
        exporter.key(world);
    }
    return exporter.finish(world, path, error);
}

}  // namespace anemone
