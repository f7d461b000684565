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

/// Saved states along the simulated time, so that scrubbing back restores the nearest one before
/// the new time and simulates only from there, not from t = 0. A state is kept every `interval`
/// s of simulated time; past the memory cap, every other one is dropped and the interval doubles,
/// so any length of scene fits.
class Timeline {
public:
    explicit Timeline(double interval = 0.5, std::size_t maxBytes = std::size_t(512) << 20)
        : interval_(interval), maxBytes_(maxBytes) {}

    /// Keeps the world's state when it has passed the next mark.
    void record(const World& world) {
        if (!states_.empty() && world.time() < states_.back().time() + interval_ - 1e-9) return;
        if (!states_.empty() && world.time() <= states_.back().time()) return;
        states_.push_back(world.saveState());
        bytes_ += states_.back().bytes();
        while (bytes_ > maxBytes_ && states_.size() > 2) thin();
    }
    /// Puts the world at the latest state at or before `time`; false when there is none.
    bool restoreBefore(World& world, double time) const {
        for (auto it = states_.rbegin(); it != states_.rend(); ++it) {
            if (it->time() <= time + 1e-9) {
                world.restoreState(*it);
                return true;
            }
        }
        return false;
    }
    /// Forgets the states after `time` (an edit changes what comes after it).
    void dropAfter(double time) {
        while (!states_.empty() && states_.back().time() > time + 1e-9) {
            bytes_ -= states_.back().bytes();
            states_.pop_back();
        }
    }
    [[nodiscard]] std::size_t size() const { return states_.size(); }

private:
    void thin() {
        std::vector<WorldState> kept;
        bytes_ = 0;
        for (std::size_t i = 0; i < states_.size(); i += 2) {
            bytes_ += states_[i].bytes();
            kept.push_back(std::move(states_[i]));
        }
        states_ = std::move(kept);
        interval_ *= 2.0;
    }

    double interval_;
    std::size_t maxBytes_, bytes_ = 0;
    std::vector<WorldState> states_;
};

}  // namespace anemone::cli
