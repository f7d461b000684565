// What a FieldSnapshot holds: every singularity evaluated at one time, flattened into arrays per
// kind for the lane kernel (field_kernels.hpp). Each kind lists its arrays once (`arrays()`), and
// clearing a snapshot, copying a culled selection of it and measuring it all go through that
// list, so a new array is added in one place.
#pragma once

#include <anemone/field.hpp>

#include <array>
#include <cstddef>
#include <memory>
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

/// The sphere theorem's doublet round each rock (docs/flow.md#rocks): the flow at the rock's
/// centre, taken as uniform over it, is turned round a sphere of the rock's mean radius a by
/// (a^3 / 2) (U / r^3 - 3 (U . x) x / r^5).
struct RockDoublets {
    std::vector<double> x, y, z;       ///< the centre, m
    std::vector<double> ux, uy, uz;    ///< U, the flow at the centre, m/s
    std::vector<double> halfCube;      ///< a^3 / 2, m^3
    std::vector<double> innerRadius2;  ///< (a / 2)^2: nearer the centre (inside the rock) r is held

    [[nodiscard]] std::array<std::vector<double>*, 8> arrays() {
        return {&x, &y, &z, &ux, &uy, &uz, &halfCube, &innerRadius2};
    }
    [[nodiscard]] std::size_t size() const { return x.size(); }
};

/// The boundary layer's factor at a height above the floor: ln(1 + z/z0) / ln(1 + delta/z0) (the
/// log law, u* = kappa U / ln(1 + delta/z0)) up to delta/2, blended to 1 by a smoothstep between
/// delta/2 and delta, 1 above; 0 at and below the floor (applySeabedLanes).
struct LogLayer {
    double roughness = 1.0, layerHeight = 1.0;  ///< z0, delta, m
    double inverseLogAtTheTop = 0.0;            ///< 1 / ln(1 + delta/z0)
};

/// The seabed as the kernel reads it: the doublets above, and the obstacles, settings and canopy
/// for the wall layer, the boundary layer and the canopy's shelter (seabed.cpp). Inactive (no
/// obstacles) for the open sea.
struct SeabedSnapshot {
    std::shared_ptr<const Obstacles> obstacles;
    SeabedSettings settings;
    LogLayer logLayer;  ///< from the settings, once per snapshot
    RockDoublets doublets;
    std::shared_ptr<const Canopy> canopy;  ///< null: none (read only over a terrain)

    [[nodiscard]] bool active() const { return obstacles != nullptr; }
    void clear() {
        obstacles.reset();
        canopy.reset();
        for (auto* a : doublets.arrays()) a->clear();
    }
};

struct SnapshotData {
    double time = 0.0;
    RadialSingularities radial;
    WhirlSingularities whirl;
    std::vector<DirectionalField> directional;
    std::vector<FlatWave> waves;
    SeabedSnapshot seabed;

    /// Empties every array, keeping its capacity.
    void clear() {
        for (auto* a : radial.arrays()) a->clear();
        for (auto* a : whirl.arrays()) a->clear();
        directional.clear();
        waves.clear();
        seabed.clear();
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
