// The loop every animated export shares (anemone/export.hpp).
#include <anemone/export.hpp>

#include <algorithm>
#include <cmath>

namespace anemone {

KeySchedule keySchedule(double duration, double fps, double timeStep, double denseStart) {
    KeySchedule schedule;
    schedule.timeStep = timeStep;
    schedule.stepsPerKey = std::max<long long>(1, std::llround(1.0 / (fps * timeStep)));
    const long long steps = std::max<long long>(1, std::llround(duration / timeStep));
    if (schedule.stepsPerKey > 1) {
        schedule.denseKeys = std::clamp<long long>(std::llround(denseStart / timeStep), 0, steps);
    }
    const long long rest = steps - schedule.denseKeys;
    schedule.keyCount = std::max<long long>(
        2, 1 + schedule.denseKeys + std::llround(double(rest) / double(schedule.stepsPerKey)));
    return schedule;
}

bool exportAnimation(World& world, AnimationExporter& exporter, const KeySchedule& schedule,
                     const std::filesystem::path& path, std::string& error,
                     const ExportProgress& progress) {
    exporter.begin(world, schedule);
    for (long long k = 0; k < schedule.keyCount; ++k) {
        if (k > 0) {
            for (long long s = 0; s < schedule.stepsBefore(k); ++s) world.step(schedule.timeStep);
        }
        exporter.key(world);
        if (progress) progress(k + 1, schedule.keyCount);
    }
    return exporter.finish(world, path, error);
}

}  // namespace anemone
