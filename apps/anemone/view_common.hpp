// What the commands that show a scene share (render, view, export): the camera and the frame
// clock that maps output frames onto the solver's steps.
#pragma once

#include <anemone/render.hpp>
#include <anemone/scene.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace anemone::cli {

/// "--camera X,Y,Z:TX,TY,TZ[:FOV]": position, target, vertical field of view in degrees.
struct CameraOption {
    std::string text;
    std::optional<render::Camera> camera;  ///< parsed by the option's check
};
void addCameraOption(CLI::App& command, CameraOption& option);

/// The camera at time t: the option's, else the scene's [camera] track, else one that frames the
/// world as built (`framing`, computed once).
[[nodiscard]] render::Camera cameraAt(const CameraOption& option, const Scene& scene,
                                      const render::Camera& framing, double time);

/// "WxH" for --size.
struct ImageSize {
    int width = 1280, height = 720;
};
void addSizeOption(CLI::App& command, ImageSize& size);

/// Drives a world through output frames at `fps`: advance(t) steps the solver up to the first
/// step at or after t and returns the blend between the last two steps that gives time t (1 =
/// the newest). `onStep` is told after each step whether the renderer must capture it (the
/// last two steps before a frame).
class FrameClock {
public:
    explicit FrameClock(double solverStep) : dt_(solverStep) {}
    template <class Step, class Capture>
    double advance(World& world, double time, Step&& step, Capture&& capture) {
        const double remaining = time - world.time();
        const auto steps =
            remaining > 1e-12 ? static_cast<long long>(std::ceil(remaining / dt_ - 1e-9)) : 0;
        for (long long k = 0; k < steps; ++k) {
            step();
            if (k + 2 >= steps) capture();
        }
        if (world.time() <= 0.0) return 1.0;
        return std::clamp(1.0 - (world.time() - time) / dt_, 0.0, 1.0);
    }

private:
    double dt_;
};

}  // namespace anemone::cli
