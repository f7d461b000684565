// Hand-modelled skeletons from files an artist's tool writes (the paper exported Maya skeletons
// with a MEL script of its own): polylines of an OBJ file (`l` elements) and the joint chains of a
// glTF skin (as Blender exports an armature).
#pragma once

#include <anemone/world.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anemone::detail {

struct ImportedChain {
    std::vector<Vec3> nodes;  ///< root first, m
    std::vector<double>
        radii;  ///< one per node when the file gives them (glTF extras.radius), else empty
    int parentChain = -1;  ///< a branch: the chain it starts on, at parentNode
    int parentNode = -1;
};

/// Reads the chains, or returns nullopt with `error` set to what is wrong.
std::optional<std::vector<ImportedChain>> importObjPolylines(const std::filesystem::path& file,
                                                             std::string& error);
std::optional<std::vector<ImportedChain>> importGltfSkin(const std::filesystem::path& file,
                                                         std::string& error);

}  // namespace anemone::detail
