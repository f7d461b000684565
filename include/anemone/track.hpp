// Key-framed values: the way every animated parameter of a singularity or a carrier changes
// over time (positions, intensities, axes). A Track with one key is a constant.
#pragma once

#include <anemone/enum_names.hpp>

#include <glm/vec3.hpp>

#include <array>
#include <span>
#include <utility>
#include <vector>

namespace anemone {

using Vec3 = glm::dvec3;
using Colour = std::array<float, 3>;  ///< linear RGB, 0..1

enum class Interpolation {
    Step,    ///< hold each key's value until the next key
    Linear,  ///< straight lines between keys
    Smooth,  ///< cubic Hermite with Catmull-Rom tangents (non-uniform key spacing handled)
};

enum class Extrapolation {
    Clamp,  ///< before the first key: its value; after the last: the last key's value
    Loop,   ///< time wraps with period (last.time - first.time)
};

ANEMONE_EXHAUSTIVE_NAMES_BEGIN
constexpr std::string_view nameOf(Interpolation v) {
    switch (v) {
        case Interpolation::Step:
            return "step";
        case Interpolation::Linear:
            return "linear";
        case Interpolation::Smooth:
            return "smooth";
    }
    return {};
}
constexpr std::string_view nameOf(Extrapolation v) {
    switch (v) {
        case Extrapolation::Clamp:
            return "clamp";
        case Extrapolation::Loop:
            return "loop";
    }
    return {};
}
ANEMONE_EXHAUSTIVE_NAMES_END

template <class T>
struct Key {
    double time = 0.0;  ///< s
    T value{};
};

/// A key-framed value of type T (double or Vec3). Keys are kept sorted by time; keys that share a
/// time collapse to the last one given, so a track can never divide by a zero interval.
template <class T>
class Track {
public:
    Track() = default;
    /// A constant track (one key at t = 0).
    Track(T constant);  // NOLINT(google-explicit-constructor): a constant is a track
    Track(std::vector<Key<T>> keys, Interpolation interpolation = Interpolation::Linear,
          Extrapolation extrapolation = Extrapolation::Clamp);

    /// The value at time t (s).
    [[nodiscard]] T at(double time) const;
    /// d(value)/dt at time t, by the derivative of the interpolant (zero for Step and beyond a
    /// clamped end).
    [[nodiscard]] T derivativeAt(double time) const;

    [[nodiscard]] std::span<const Key<T>> keys() const { return keys_; }
    [[nodiscard]] Interpolation interpolation() const { return interpolation_; }
    [[nodiscard]] Extrapolation extrapolation() const { return extrapolation_; }
    [[nodiscard]] bool isConstant() const { return keys_.size() <= 1; }
    /// Time of the last key (0 for an empty or constant track), s.
    [[nodiscard]] double endTime() const { return keys_.empty() ? 0.0 : keys_.back().time; }

    /// Replaces the whole track by a constant: what a host does when it drives a value itself.
    void set(T constant);

private:
    // Maps t into the keyed interval for Loop; leaves it alone for Clamp.
    [[nodiscard]] double wrap(double time) const;
    // Index k such that keys_[k].time <= t < keys_[k+1].time (t already inside the range).
    [[nodiscard]] std::size_t segmentAt(double time) const;
    // Catmull-Rom tangent (per second) at key k, with wrap-around neighbours for Loop.
    [[nodiscard]] T tangentAt(std::size_t k) const;

    std::vector<Key<T>> keys_;
    Interpolation interpolation_ = Interpolation::Linear;
    Extrapolation extrapolation_ = Extrapolation::Clamp;
};

extern template class Track<double>;
extern template class Track<Vec3>;

/// The track moved by `delta`: every key's value, or the constant (dragging a fish moves its
/// whole path).
template <class T>
[[nodiscard]] Track<T> offsetTrack(const Track<T>& track, T delta) {
    if (track.isConstant()) return Track<T>(track.at(0.0) + delta);
    std::vector<Key<T>> keys(track.keys().begin(), track.keys().end());
    for (Key<T>& k : keys) k.value += delta;
    return Track<T>(std::move(keys), track.interpolation(), track.extrapolation());
}

}  // namespace anemone
