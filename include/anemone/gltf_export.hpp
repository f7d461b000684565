// Animated glTF 2.0 export of a seascape (docs/decisions/0004-gltf-export.md).
//
// The fibers of each look (a species' tentacles, its feet, a meadow's blades) are one skinned
// mesh: their rest skins (anemone::skin, the same vertices the renderer draws) bound rigidly to
// one joint per segment, the joint's frame being a node's skin frame (skin::skinFrames), so that
// playing the joints' rotation keys reproduces the simulated skin at every key (exactly in
// floats, within the stated bound of KHR_mesh_quantization's 16-bit keys); or, as a level of
// detail (segmentsPerJoint), to fewer joints that the skin between them blends. Materials carry
// each look's colours (the brightest tone as the base colour factor, the gradient and stripes as
// COLOR_0 relative to it). The terrain and the rocks are static meshes; each fish is a mesh on a
// node animated along its carrier.
#pragma once

#include <anemone/enum_names.hpp>
#include <anemone/world.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace anemone {

/// How the .glb's binary data is packed.
enum class GltfCompression {
    None,  ///< plain buffers: every glTF reader takes them
    /// EXT_meshopt_compression (required): meshoptimizer's codecs over the indices, vertex
    /// attributes and keys, rotations through its quaternion filter; for three.js
    /// (MeshoptDecoder), Babylon.js and engines, not for Blender's importer.
    Meshopt,
};

ANEMONE_EXHAUSTIVE_NAMES_BEGIN
constexpr std::string_view nameOf(GltfCompression v) {
    switch (v) {
        case GltfCompression::None:
            return "none";
        case GltfCompression::Meshopt:
            return "meshopt";
    }
    return {};
}
ANEMONE_EXHAUSTIVE_NAMES_END

struct GltfExportSettings {
    double duration = 10.0;  ///< s of animation
    /// Keys per second wanted. Keys fall on solver steps (every round(1 / (fps dt)) steps, at
    /// least every step), so that every key is a simulated state, not an interpolated one.
    double fps = 10.0;
    /// The first seconds keyed at every solver step: fibers at rest meet the flow and bend fast
    /// there, faster than `fps` keys follow (docs/decisions/0004).
    double denseStart = 0.5;
    int ringVertices = 8;
    /// Segments per joint. 1 (the default): a joint per segment, so that the keys reproduce the
    /// simulated skin exactly. K > 1, a level of detail: a joint every K nodes and one at the
    /// tip, the nodes between blended by linear-blend skinning, for viewers whose cost grows with
    /// joints and tracks (docs/decisions/0004 gives the error this costs).
    int segmentsPerJoint = 1;
    /// KHR_mesh_quantization: fiber positions as 16-bit integers over each group's bounds,
    /// normals as 8-bit, colours and weights as 8-bit, joint rotations as 16-bit (docs/decisions/
    /// 0004 gives the bounds this keeps to). False: 32-bit floats throughout.
    bool quantize = true;
    GltfCompression compression = GltfCompression::None;
    /// Told after each key (frame): done, total.
    std::function<void(long long, long long)> progress;
};

struct GltfExportStats {
    std::uint64_t nodes = 0;  ///< glTF nodes
    std::uint64_t joints =
        0;  ///< of which fiber joints (one per segment, or fewer: segmentsPerJoint)
    std::uint64_t channels =
        0;  ///< animation channels (a rotation per joint; translations that move)
    std::uint64_t meshes = 0;     ///< glTF meshes
    std::uint64_t vertices = 0;   ///< all meshes
    std::uint64_t triangles = 0;  ///< all meshes
    std::uint64_t keys = 0;       ///< keyframes per animated node
    std::uint64_t denseKeys = 0;  ///< of which the ones a solver step apart at the start
    double keyInterval = 0.0;     ///< s between keys
    double duration = 0.0;        ///< s, the animation's length (the last key's time)
    std::uint64_t bytes = 0;      ///< of the .glb
};

/// The most nodes a fiber may have in a glTF export: JOINTS_0 indexes a skin's joints with 16
/// bits, and a fiber's joints are its segments.
inline constexpr std::size_t kMaxGltfFiberNodes = 65536;

/// Empty when `world` can be exported as glTF, else why not (a fiber over kMaxGltfFiberNodes).
[[nodiscard]] std::string gltfExportProblem(const WorldDesc& world);

/// Steps `world` (from its current state, normally at rest) through `settings.duration`,
/// sampling keys, and writes a binary glTF to `path` in full or not at all (a temporary file,
/// then renamed). False, with the reason in `error`, when it cannot be written or the world
/// cannot be exported (gltfExportProblem).
bool exportGltf(World& world, const GltfExportSettings& settings, const std::filesystem::path& path,
                GltfExportStats& stats, std::string& error);

}  // namespace anemone
