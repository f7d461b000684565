// The flow itself as an OpenVDB file: the analytic velocity V(p, t) (eq. 1) sampled at the voxel
// centres of a box, as a `vec3s` grid named `velocity` (m/s, world axes, Z up, metres). Houdini,
// Blender, Omniverse and every renderer that reads VDB volumes can then drive particles, smoke or
// other hair with the same water that moves the anemones. Built with Debian's libopenvdb-dev
// (the anemone::vdb library, CMake option ANEMONE_BUILD_VDB).
#pragma once

#include <anemone/field.hpp>
#include <anemone/output_file.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

namespace anemone {

/// The box sampled and its voxel size. Voxel (i, j, k) has its centre at
/// low + (i + 1/2, j + 1/2, k + 1/2) voxel, for i < counts[0] and so on: the box is covered, its
/// high side rounded up to whole voxels.
struct VelocityGridBox {
    Vec3 low{0, 0, 0}, high{1, 1, 1};  ///< m
    double voxel = 0.1;                ///< m, the edge of a voxel
    /// Voxels along x, y and z: ceil((high - low) / voxel), at least 1 (0 for a bad box).
    [[nodiscard]] std::array<std::uint64_t, 3> counts() const;
    [[nodiscard]] std::uint64_t voxelCount() const;
    [[nodiscard]] Vec3 centre(std::uint64_t i, std::uint64_t j, std::uint64_t k) const;
};

/// The most voxels one grid may hold: OpenVDB indexes voxels with 32-bit coordinates, and a grid
/// of this many takes about 3 GB while it is written.
inline constexpr std::uint64_t kMaxGridVoxels = std::uint64_t(1) << 26;

/// Empty when `box` can be sampled, else what is wrong with it and how to fix it (low below high
/// on every axis, a positive finite voxel, at most kMaxGridVoxels voxels).
[[nodiscard]] std::string velocityGridProblem(const VelocityGridBox& box);

/// Samples `field` at `time` (s) over `box` and writes the grid to `path`, in full or not at all
/// (`staging` as for OutputFile). The grid carries its time as metadata `time` (s). False, with
/// the reason in `error`, when the box is refused (velocityGridProblem) or the file cannot be
/// written; `bytes` is the file's size.
bool writeVelocityGrid(const FlowField& field, double time, const VelocityGridBox& box,
                       const std::filesystem::path& path, std::uint64_t& bytes, std::string& error,
                       OutputFile::Staging staging = OutputFile::Staging::Temporary);

}  // namespace anemone
