// Meshes of what is not a fiber: the sea floor, rocks, fish, and the spheres that show where a
// singularity is. Pure geometry (float32 for upload), shared by the renderer and the glTF
// exporter, so that both show the same seascape.
#pragma once

#include <anemone/world.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace anemone::scenery {

struct ColouredMesh {
    std::vector<glm::vec3> positions;    ///< m
    std::vector<glm::vec3> normals;      ///< unit
    std::vector<glm::vec3> colours;      ///< linear RGB
    std::vector<std::uint32_t> indices;  ///< triangles, counter-clockwise seen from outside
    /// Fish only: how much each vertex bends with the swimming wave, 0 at the head, 1 at the tail.
    std::vector<float> flex;
};

/// The terrain's heightfield as a triangle grid (every `stride`-th sample), sand coloured with a
/// little noise.
[[nodiscard]] ColouredMesh terrainMesh(const Terrain& terrain, int stride = 1);

/// A rock: an icosphere subdivided `subdivisions` times, its radius displaced as
/// Rock::surfaceRadius (what the fibers collide with).
[[nodiscard]] ColouredMesh rockMesh(const Rock& rock, int subdivisions = 4);

/// A unit sphere (icosphere), for singularity gizmos.
[[nodiscard]] ColouredMesh sphereMesh(int subdivisions = 2, glm::vec3 colour = {1, 1, 1});

/// A fish one metre long in its own frame (x forward: the nose at x = +0.5, y left, z up), body,
/// tail, fins and eyes in `look`'s colours, with `flex` set for the swimming wave: 0 to 1 from the
/// head to the tail, and kPectoralFlex + 0 to 1 from root to tip on the pectoral fins, which beat.
[[nodiscard]] ColouredMesh fishMesh(const Carrier::Look& look);
inline constexpr float kPectoralFlex = 2.0f;

/// The length a carrier's fish is drawn with: its look's, or for an automatic (negative) one an
/// eighth of the diagonal of the fibers' rest bounds (0.15 m with no fibers); 0 = none.
[[nodiscard]] double fishLength(const Carrier::Look& look, const World& world);

/// The swimming wave's sideways offset (in body lengths) of a point at body coordinate x
/// (-0.5 tail .. 0.5 nose) with flex w at time t: a travelling wave growing towards the tail.
/// The renderer's vertex shader computes the same expression.
[[nodiscard]] float fishWave(float x, float w, double time);

}  // namespace anemone::scenery
