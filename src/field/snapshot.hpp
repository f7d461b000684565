// What a FieldSnapshot holds: every singularity evaluated at one time, flattened into arrays per
// kind for the lane kernel (field_kernels.hpp). Each kind lists its arrays once (`arrays()`), and
// clearing a snapshot, copying a culled selection of it and measuring it all go through that
// list, so a new array is added in one place.
#pragma once

#include <anemone/field.hpp>

#include <array>
#include <cstddef>
#include <vector>

namespace anemone::detail {

/// Sources and Holes, merged: a Hole is stored with its Phi negated (eq. 3). One entry each.
struct RadialSingularities {
    std::vector<double> x, y, z, phi;
    std::vector<double> core;  ///< |Phi| / Phi_max, the core term of eq. 2's denominator
    /// With culling (docs/paper-map.md#culling): each one's reach squared, m^2; empty for the
    /// exact field.
    std::vector<double> reach2;

    [[nodiscard]] std::array<std::vector<double>*, 6> arrays() {
        return {&x, &y, &z, &phi, &core, &reach2};
    }
    [[nodiscard]] std::array<const std::vector<double>*, 6> arrays() const {
        return {&x, &y, &z, &phi, &core, &reach2};
    }
    [[nodiscard]] std::size_t size() const { return x.size(); }
};

/// Whirlwinds, axis normalised.
struct WhirlSingularities {
    std::vector<double> x, y, z, axisX, axisY, axisZ, phi, core;
    std::vector<double> reach2;  ///< as RadialSingularities::reach2

    [[nodiscard]] std::array<std::vector<double>*, 9> arrays() {
        return {&x, &y, &z, &axisX, &axisY, &axisZ, &phi, &core, &reach2};
    }
    [[nodiscard]] std::array<const std::vector<double>*, 9> arrays() const {
        return {&x, &y, &z, &axisX, &axisY, &axisZ, &phi, &core, &reach2};
    }
    [[nodiscard]] std::size_t size() const { return x.size(); }
};

/// Directional fields: direction already swayed, waves flattened.
struct DirectionalField {
    Vec3 direction{1, 0, 0};
    double phi = 0.0;
    double altitudeReference = 0.0, altitudeGain = 0.0;
    std::size_t firstWave = 0, waveCount = 0;
};
struct FlatWave {
    Vec3 wavevector{0, 0, 0};  ///< rad/m
    double amplitude = 0.0, angularFrequency = 0.0, phase = 0.0;
    /// phase - angularFrequency * time at the snapshot's time, rad, and the same reduced to
    /// [-pi, pi] (what the float solver uses: the phase across the scene stays small).
    double phaseNow = 0.0, phaseNowWrapped = 0.0;
};

struct SnapshotData {
    double time = 0.0;
    RadialSingularities radial;
    WhirlSingularities whirl;
    std::vector<DirectionalField> directional;
    std::vector<FlatWave> waves;

    /// Empties every array, keeping its capacity.
    void clear() {
        for (auto* a : radial.arrays()) a->clear();
        for (auto* a : whirl.arrays()) a->clear();
        directional.clear();
        waves.clear();
    }
    [[nodiscard]] bool windowed() const { return !radial.reach2.empty() || !whirl.reach2.empty(); }
};

/// Appends entry j of `from` to `to`, every array but the reach (the culling index has its own).
template <class Kind>
void appendEntry(Kind& to, const Kind& from, std::size_t j) {
    const auto source = from.arrays();
    const auto target = to.arrays();
    for (std::size_t a = 0; a < target.size(); ++a) {
        if (source[a] == &from.reach2) continue;
        target[a]->push_back((*source[a])[j]);
    }
}

}  // namespace anemone::detail
