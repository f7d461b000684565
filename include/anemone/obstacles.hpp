// Things fibers cannot go into: a terrain heightfield and rocks (the paper's future work: "a
// penalty method for collision detection and response" against objects with no field). Fiber
// nodes are kept outside them by rotating joints, so segment lengths stay exact.
#pragma once

#include <anemone/track.hpp>

#include <glm/vec2.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace anemone {

/// A heightfield z = h(x, y) on a regular grid, bilinear between samples; beyond its edges the
/// edge heights continue.
struct Terrain {
    glm::dvec2 origin{0, 0};  ///< m, the (x, y) of sample (0, 0)
    double cellSize = 0.1;    ///< m
    int countX = 0, countY = 0;
    std::vector<double> heights;  ///< (countY x countX), row-major, m

    [[nodiscard]] double heightAt(double x, double y) const;
    /// Upward unit normal of the surface at (x, y).
    [[nodiscard]] Vec3 normalAt(double x, double y) const;
};

/// Terrain from fractal Perlin noise (glm::perlin), as the paper's section 5.3.
struct TerrainParams {
    glm::dvec2 center{0, 0};
    double sizeX = 4.0, sizeY = 4.0;  ///< m
    double cellSize = 0.05;           ///< m
    double amplitude = 0.15;          ///< m, the height of the first octave
    double wavelength = 2.0;          ///< m, of the first octave
    int octaves = 4;                  ///< each half the wavelength and `persistence` the height
    double persistence = 0.5;
    double baseHeight = 0.0;  ///< m
    std::uint32_t seed = 1;
};
[[nodiscard]] Terrain makePerlinTerrain(const TerrainParams& params);
/// Height samples along x and y that makePerlinTerrain makes (as doubles: a hostile size would
/// overflow an int), so that a caller can refuse a terrain before it is built.
[[nodiscard]] std::array<double, 2> terrainSampleCounts(const TerrainParams& params);

/// A rock: a sphere whose radius is displaced by Perlin noise over its directions.
struct Rock {
    Vec3 center{0, 0, 0};
    double radius = 0.2;      ///< m
    double roughness = 0.25;  ///< relative displacement of the radius
    double frequency = 1.5;   ///< noise cycles over the unit sphere
    std::uint32_t seed = 1;

    /// The surface's distance from the centre in a unit direction, m.
    [[nodiscard]] double surfaceRadius(Vec3 direction) const;
};

struct Obstacles {
    std::optional<Terrain> terrain;
    std::vector<Rock> rocks;

    [[nodiscard]] bool empty() const { return !terrain && rocks.empty(); }
    /// An approximate signed distance (negative inside) and the outward direction at p, of the
    /// nearest obstacle. Exact enough to push a point out in a few steps.
    [[nodiscard]] double signedDistance(Vec3 p, Vec3& outward) const;
};

}  // namespace anemone
