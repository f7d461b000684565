// Saved states along a world's simulated time, for a host that scrubs: the viewer, a DCC's
// timeline. Header-only, on World::saveState / restoreState.
#pragma once

#include <anemone/world.hpp>

#include <cstddef>
#include <vector>

namespace anemone {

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

}  // namespace anemone
