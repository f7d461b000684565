// Scene files: a TOML description of fibers, singularities, carriers and settings, read into a
// WorldDesc with diagnostics that name file:line:column, the key path, the bad value and what is
// allowed. The format is documented in docs/scene-format.md.
#pragma once

#include <anemone/world.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace anemone {

struct Diagnostic {
    enum class Severity { Warning, Error };
    Severity severity = Severity::Error;
    std::string file;
    int line = 0;         ///< 1-based; 0 when the problem is the whole file
    int column = 0;       ///< 1-based
    std::string keyPath;  ///< e.g. "fiber[2].radii[3]"
    std::string message;
    bool unknownKey = false;  ///< a key nobody reads (a typo?), reported as a warning

    /// "file:line:column: error: key.path: message"
    [[nodiscard]] std::string format() const;
};

/// Where a scene is seen from by default (`[camera]`); tracks, so a camera can travel.
struct SceneCamera {
    Track<Vec3> position{Vec3{0, -2, 1}};  ///< m
    Track<Vec3> target{Vec3{0, 0, 0}};     ///< m, the point looked at
    double fovDegrees = 45.0;              ///< vertical field of view
};

struct Scene {
    std::string name;
    std::string description;
    double duration = 10.0;  ///< s, how long `simulate` and renders run by default
    /// The `[camera]` table; absent = renderers frame the whole scene themselves.
    std::optional<SceneCamera> camera;
    WorldDesc world;
    /// The files it was read from: the scene file, then every imported skeleton. A command
    /// refuses to write an output onto any of them.
    std::vector<std::filesystem::path> sources;
};

struct SceneLoadResult {
    std::optional<Scene> scene;  ///< empty when there are errors
    std::vector<Diagnostic> diagnostics;

    [[nodiscard]] bool hasErrors() const;
    [[nodiscard]] bool hasUnknownKeys() const;
};

/// Largest scene file accepted, bytes; also the most read of an imported skeleton.
inline constexpr std::size_t kMaxSceneFileBytes = 64u << 20;
/// The most a glTF skeleton's buffers may hold, bytes.
inline constexpr std::size_t kMaxImportBufferBytes = 256u << 20;
/// The most nodes in one scene (the most in one fiber, kMaxNodesPerFiber, is the core's).
inline constexpr std::size_t kMaxSceneNodes = 50'000'000;
/// The deepest nesting of tables, keys and arrays a scene file may have.
inline constexpr std::size_t kMaxSceneNesting = 64;

/// What running a scene costs, estimated from its description before anything is built
/// (docs/robustness.md: how the constants were measured).
/// The work of a run, counted in node updates: one node through one pass of the paper's law in
/// the quasi-static mode, with no singularity in the field, is 1 (about 16 ns on one core of a
/// 2-vCPU EPYC). Measured per part (docs/robustness.md, "Costs"): the beam law costs 1.8 times
/// that in the quasi-static mode and 11.5 times in the dynamic one (per substep); every
/// singularity adds kFieldCostPerSingularity to each evaluation of the field.
inline constexpr double kBeamQuasiStaticCost = 1.8, kBeamDynamicCost = 11.5;
inline constexpr double kFieldCostPerSingularity = 0.028;
/// A seabed that shapes the flow (docs/flow.md) adds this to each evaluation of the field for
/// its floor, wall and boundary-layer pass, and kFieldCostPerSingularity for each floor image
/// and each rock's doublet: on the reef, a step's extra 1.12 ms over 31,444 nodes on one core is
/// 2.2 node updates a node.
inline constexpr double kSeabedPassCost = 2.0;
/// A canopy (docs/flow.md#canopies) adds this per node and step: its rebuild from the fibers'
/// segments and its shelter in each evaluation of the field. On the reef, one core steps 18 ns
/// a node slower with the canopy's shelter on than off (1.15 of 16 ns).
inline constexpr double kCanopyPassCost = 1.2;
/// What one column of a canopy holds: its height and shelter, the sums they come from, and the
/// last step's canopy while the next is built.
inline constexpr std::uint64_t kCanopyBytesPerColumn = 48;
/// A generous rate for this cost on one core: a warning at it means hours on any machine.
inline constexpr double kNodeUpdatesPerSecond = 1e8;

struct SceneCost {
    std::size_t fibers = 0, nodes = 0;
    std::uint64_t memoryBytes = 0;  ///< the description, the world and the solver's state
    /// nodes x iterations (x substeps in the dynamic mode), each priced by the law and mode and
    /// the field's singularities (see above)
    double nodeUpdatesPerStep = 0;
    /// One evaluation of V(p, t) at one point (a voxel, a speck's RK4 stage), in node updates.
    double fieldEvaluation = 0;
    std::uint64_t skinVertices = 0, skinTriangles = 0;  ///< at 8 vertices a ring
    /// The terrain's, the rocks' and the fish's meshes, which render and export build too.
    std::uint64_t sceneryVertices = 0;
    /// What `render` and `view` need besides memoryBytes: the skin and the scenery, on the CPU
    /// and the GPU.
    std::uint64_t renderBytes = 0;
    /// What a glTF export of `keys` keyframes needs besides memoryBytes.
    [[nodiscard]] std::uint64_t exportBytes(std::uint64_t keys) const;
};
/// Memory a scene with this many fibers and nodes needs when run.
[[nodiscard]] std::uint64_t estimateMemory(std::size_t fibers, std::size_t nodes,
                                           Precision precision);
[[nodiscard]] SceneCost estimateCost(const WorldDesc& world);
/// The default budget: the least of half the machine's physical memory, three quarters of the
/// room left under the address-space and data limits (ulimit -v, -d), and three quarters of the
/// cgroup's memory.max.
[[nodiscard]] std::uint64_t defaultMemoryBudget();

struct SceneLoadOptions {
    /// Imported skeletons, and a glTF's buffers, may lie outside the folder of the file that
    /// names them. Off: a scene can read nothing outside its own folder.
    bool allowOutsideFiles = false;
    /// Bytes the scene may need when run (estimateMemory); a scene over it is refused before
    /// it is built. 0 = defaultMemoryBudget().
    std::uint64_t memoryBudget = 0;
};

/// Reads and checks a scene file. Never throws for bad input: every problem is a diagnostic.
[[nodiscard]] SceneLoadResult loadSceneFile(const std::filesystem::path& path,
                                            const SceneLoadOptions& options = {});
/// The same for text already in memory; `fileName` is used in the diagnostics.
[[nodiscard]] SceneLoadResult parseScene(std::string_view text, std::string_view fileName,
                                         const SceneLoadOptions& options = {});

/// A scene file's text after live edits (what `anemone view` saves): the original document with
/// its [solver], [fluid], [camera], [[carrier]] and [[singularity]] tables rewritten from
/// `scene`, every other table (fibers, anemones, terrain, ...) kept as it was; comments are not
/// kept. Empty, with `error` set, when the original does not parse.
[[nodiscard]] std::string rewriteScene(std::string_view originalText, const Scene& scene,
                                       std::string& error);

}  // namespace anemone
