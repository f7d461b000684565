// Point caches: a mesh's vertex positions at every frame, in the PC2 format that Blender's Mesh
// Cache modifier, 3ds Max's Point Cache and Houdini play without any plug-in. The mesh itself (its
// faces, in the same vertex order) goes beside the cache as an OBJ file; the motion is exactly the
// skin the renderer draws at each key.
//
// PC2 layout (little-endian): "POINTCACHE2\0", int32 version 1, int32 vertex count, float32 start
// frame, float32 sample rate (frames between samples), int32 sample count; then per sample the
// vertices' x, y, z as float32.
#pragma once

#include <anemone/output_file.hpp>
#include <anemone/world.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>

namespace anemone {

/// Streams the frames of one mesh into a PC2 file, written in full or not at all: the frames go to
/// a temporary file beside the target, and only commit() puts it in place. A writer destroyed
/// without a successful commit() leaves the target as it was.
class PointCacheWriter {
public:
    /// A cache of `vertexCount` vertices whose first sample plays at frame `startFrame`, one
    /// sample every `sampleRate` frames. Check ok() (the folder may not be writable).
    PointCacheWriter(std::filesystem::path target, std::uint32_t vertexCount,
                     float startFrame = 0.0f, float sampleRate = 1.0f,
                     OutputFile::Staging staging = OutputFile::Staging::Temporary);

    /// False once anything failed; error() says what.
    [[nodiscard]] bool ok() const { return file_.ok(); }
    [[nodiscard]] const std::string& error() const { return file_.error(); }
    [[nodiscard]] std::uint32_t vertexCount() const { return vertexCount_; }
    [[nodiscard]] std::uint32_t sampleCount() const { return samples_; }

    /// One frame: `xyz` holds 3 vertexCount() floats (m). False (and error()) on a wrong size or a
    /// failed write.
    bool append(std::span<const float> xyz);
    /// Finishes the header and puts the file onto the target. False, with the reason in `error`,
    /// when it cannot; then the target is untouched.
    bool commit(std::string& error);

private:
    OutputFile file_;
    std::uint32_t vertexCount_ = 0, samples_ = 0;
};

/// Writes a triangle mesh as Wavefront OBJ (`v` and `f` lines only, so that every importer keeps
/// the vertex order a point cache relies on), in full or not at all.
bool writeObjMesh(const std::filesystem::path& path, std::span<const float> xyz,
                  std::span<const std::uint32_t> triangles, std::string& error,
                  OutputFile::Staging staging = OutputFile::Staging::Temporary);

struct PointCacheExportSettings {
    double duration = 10.0;  ///< s
    /// Frames per second wanted; frames fall on solver steps as glTF keys do (keySchedule).
    double fps = 20.0;
    int ringVertices = 8;
    /// Told after each key (frame): done, total.
    std::function<void(long long, long long)> progress;
};

struct PointCacheExportStats {
    std::uint64_t vertices = 0, triangles = 0, frames = 0, bytes = 0;
    double frameInterval = 0.0;  ///< s between frames
};

/// Steps `world` through `settings.duration` and writes the skin of every fiber: its rest mesh to
/// `meshPath` (OBJ) and its vertices at every frame to `cachePath` (PC2), both in full or not at
/// all (`staging` as for OutputFile). The PC2's sample rate is 1 and its start frame 0: frame k
/// is at k * frameInterval s.
bool exportPointCache(World& world, const PointCacheExportSettings& settings,
                      const std::filesystem::path& cachePath, const std::filesystem::path& meshPath,
                      PointCacheExportStats& stats, std::string& error,
                      OutputFile::Staging staging = OutputFile::Staging::Temporary);

}  // namespace anemone
