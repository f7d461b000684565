// Hand-modelled skeletons from files an artist's tool writes (the paper exported Maya skeletons
// with a MEL script of its own): polylines of an OBJ file (`l` elements) and the joint chains of a
// glTF skin (as Blender exports an armature).
//
// Hostile files are expected: the importers read bytes the caller read safely (input_file.hpp),
// a glTF's own buffers only through the same rules, decode no image, walk every node graph
// iteratively with cycle and duplicate checks, and stop at the node limits they are given.
#pragma once

#include <anemone/world.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "input_file.hpp"

namespace anemone::detail {

struct ImportedChain {
    std::vector<Vec3> nodes;  ///< root first, m
    std::vector<double>
        radii;  ///< one per node when the file gives them (glTF extras.radius), else empty
    int parentChain = -1;  ///< a branch: the chain it starts on, at parentNode
    int parentNode = -1;
};

struct ImportLimits {
    std::size_t maxNodesPerChain = 100000;
    std::size_t maxNodes = 0;  ///< in all the file's chains
    InputFileRules buffers;    ///< for a .gltf's external buffers (relative to its folder)
};

/// Reads the chains from the file's bytes, or returns nullopt with `error` set to what is wrong.
std::optional<std::vector<ImportedChain>> importObjPolylines(const std::string& bytes,
                                                             const ImportLimits& limits,
                                                             std::string& error);
std::optional<std::vector<ImportedChain>> importGltfSkin(const std::string& bytes, bool binary,
                                                         const std::filesystem::path& folder,
                                                         const ImportLimits& limits,
                                                         std::string& error);

/// Whether JSON text nests arrays and objects deeper than `maxDepth` (strings skipped), measured
/// without recursion: the JSON library recurses once per level (2,000,000 brackets overflow the
/// stack), so every JSON this program reads is measured first.
[[nodiscard]] bool jsonNestsDeeperThan(std::string_view json, std::size_t maxDepth);

}  // namespace anemone::detail
