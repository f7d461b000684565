// The skin (paper section 3.2): a mesh around every fiber, rebuilt from the skeleton every frame.
// Tubes are generalised cylinders, a ring of vertices per node orthogonal to the segment ending
// there, with frames carried twist-free along the fiber (parallel transport,
// docs/paper-map.md#twist-free-frames), smooth normals, UVs along and around, and a domed tip; an
// anemone's foot is closed by its oral disc; seagrass blades are flat ribbons. Renderers only
// upload what this builds.
#pragma once

#include <anemone/world.hpp>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace anemone::skin {

struct SkinSettings {
    int ringVertices = 8;  ///< vertices around a tube (the paper's 8), 3 to kMaxRingVertices
    int threads = 0;       ///< 0 = all cores
};

/// One mesh for every fiber of a world, float32 for upload. Vertex ranges per fiber are fixed
/// once built; update() rewrites positions and normals in place.
struct Mesh {
    std::vector<glm::vec3> positions;    ///< m
    std::vector<glm::vec3> normals;      ///< unit
    std::vector<glm::vec2> uvs;          ///< u around (0..1), v along (0 at the root, 1 at the tip)
    std::vector<std::uint32_t> indices;  ///< triangles, counter-clockwise seen from outside
    struct Range {
        std::uint32_t firstVertex = 0, vertexCount = 0, firstIndex = 0, indexCount = 0;
    };
    std::vector<Range> fibers;  ///< per fiber
};

/// Vertex and triangle counts of one fiber's skin, as documented:
/// - Tube: (nodes + 1) rings of R vertices (a ring per node and one closing the domed tip);
///   2 R triangles per band between rings (nodes bands), R - 2 for the cap.
/// - Column: nodes rings of R, plus the disc's centre; 2 R (nodes - 1) + R triangles.
/// - Ribbon: 2 vertices per node; 2 (nodes - 1) triangles.
/// The most vertices around a tube's ring (a column has four times as many).
inline constexpr int kMaxRingVertices = 1024;

struct SkinCounts {
    std::uint32_t vertices = 0, triangles = 0;
};
[[nodiscard]] SkinCounts skinCounts(FiberLook::Skin skin, int nodes, int ringVertices);

/// Vertices around one ring of a skin: `ringVertices` for a tube; four times that for a column,
/// whose radius is many tentacles' (a giant anemone's foot is 20 times its tentacles' width), so
/// that its outline and shading show no facets at 1280 x 720; 2 for a ribbon.
[[nodiscard]] int ringVerticesOf(FiberLook::Skin skin, int ringVertices);

/// The frame a fiber's skin is built on at node i: ring i is position + r_i (cos a normal +
/// sin a binormal), and every vertex belongs rigidly to one node's frame (the tip's dome ring and
/// a column's disc centre to the top node's). Exporters bind a joint to each of these.
struct SkinFrame {
    Vec3 position{0, 0, 0};
    Vec3 tangent{0, 0, 1};  ///< along segment i (node 0: segment 1)
    Vec3 normal{1, 0, 0};   ///< carried twist-free from the root
    Vec3 binormal{0, 1, 0};
};
/// The skin frames of one fiber, now (nodeCount(fiber) of them).
void skinFrames(const World& world, FiberId fiber, std::vector<SkinFrame>& out);

/// The node whose frame vertex `vertex` (0-based within its fiber's range) rides on.
[[nodiscard]] int vertexNode(FiberLook::Skin skin, int nodes, int ringVertices, int vertex);

/// A fiber's colour at `along` (0 at the root, 1 at the tip, node i of n at i / (n - 1)): the
/// gradient from base to tip, with stripes as bands of `stripeColour`. Linear RGB.
[[nodiscard]] glm::vec3 fiberColour(const FiberLook& look, float along);

/// Cells along a fiber for its look's pattern: as many as keep a cell as long as it is wide round
/// the fiber's mean radius, at least 1.
[[nodiscard]] float patternCellsAlong(const FiberDesc& fiber);

/// How much of a look's pattern colour covers its skin at `uv` (the skin's u round, v along), 0
/// to 1, antialiased over `pixel` cells: the surface shader's own function (src/skin/
/// pattern_code.inl), for an export that bakes the pattern into a texture. `along`:
/// patternCellsAlong of the fiber.
[[nodiscard]] float patternCover(const FiberLook& look, float along, glm::vec2 uv, float pixel);

/// Per-vertex colours of a mesh made by build(), from each fiber's FiberLook: the gradient from
/// base to tip along v, stripes as bands of `stripeColour`, a column's disc centre in
/// `discColour`. Linear RGB.
[[nodiscard]] std::vector<glm::vec3> vertexColours(const World& world, const Mesh& mesh);

/// Builds and updates the skin of a world's fibers, in parallel across fibers.
class SkinBuilder {
public:
    SkinBuilder(const World& world, const SkinSettings& settings = {});
    ~SkinBuilder();
    SkinBuilder(SkinBuilder&&) noexcept;
    SkinBuilder& operator=(SkinBuilder&&) noexcept;

    /// The topology (indices, UVs, ranges) and the current shape.
    [[nodiscard]] Mesh build(const World& world);
    /// Rewrites positions and normals of a mesh made by build() for the world's current shape.
    void update(const World& world, Mesh& mesh);
    [[nodiscard]] const SkinSettings& settings() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace anemone::skin
