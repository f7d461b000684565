// Recordings of a run: every node's position, frame by frame, in the layout `anemone simulate`
// writes (docs/simulate-format.md): a compact little-endian binary, or CSV text. Written in full
// or not at all. The command-line tool, the Python module and distributed bakes (one shard per
// group of fibers) all write through this.
#pragma once

#include <anemone/output_file.hpp>
#include <anemone/world.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anemone {

class SimulationFileWriter {
public:
    enum class Format { Binary, Csv };
    /// Csv for a name ending in ".csv", else Binary (what `anemone simulate --out` does).
    [[nodiscard]] static Format formatFor(const std::filesystem::path& path);

    /// What is wrong with a recording of fibers of `nodeCounts` nodes (each 1 to
    /// kMaxNodesPerFiber), or nullopt: the constructor refuses such a recording, and a binding
    /// can raise it as a bad argument first.
    [[nodiscard]] static std::optional<std::string> layoutProblem(
        const std::vector<int>& nodeCounts);

    /// A recording of fibers with `nodeCounts` nodes each (their order is the file's), of
    /// exactly `frameCount` frames, stepped by `timeStep` s. Frames go to a temporary file
    /// beside `target` (unless `staging` is Direct); only commit() puts it in place. Check ok().
    SimulationFileWriter(std::filesystem::path target, Format format, std::vector<int> nodeCounts,
                         std::uint32_t frameCount, double timeStep,
                         OutputFile::Staging staging = OutputFile::Staging::Temporary);

    [[nodiscard]] bool ok() const { return file_.ok(); }
    [[nodiscard]] const std::string& error() const { return file_.error(); }
    [[nodiscard]] std::size_t nodeCount() const { return nodes_; }

    /// One frame: solver step `step` at `time` s, every node fiber by fiber, root first.
    bool frame(std::uint64_t step, double time, std::span<const Vec3> positions);
    /// One frame of a world with the fibers of the recording.
    bool frame(std::uint64_t step, const World& world);
    /// Puts the file in place once every frame is written; false with the reason otherwise
    /// (then the target is untouched).
    bool commit(std::string& error);

private:
    OutputFile file_;
    Format format_;
    std::vector<int> nodeCounts_;
    std::size_t nodes_ = 0;
    std::uint32_t frameCount_ = 0, framesWritten_ = 0;
    std::vector<Vec3> scratch_;
};

/// The binary layout's header as a reader may trust it: the magic, the version, per-fiber node
/// counts that add up to the total, and a file size that is exactly the header and the frames
/// it announces. What Python's read_simulation maps the frames with.
struct SimulationFileHeader {
    std::uint32_t frameCount = 0;
    std::uint64_t nodeCount = 0;
    double timeStep = 0;
    std::vector<std::uint32_t> nodeCounts;  ///< one per fiber
    std::uint64_t framesOffset = 0;         ///< where frame 0 starts, bytes
    std::uint64_t frameBytes = 0;           ///< 16 + 24 x nodeCount
};
/// A distributed bake's manifest.json (written by Python's anemone.bake): which fibers each
/// shard, a recording beside it, holds.
struct BakeManifest {
    struct Shard {
        std::string file;                   ///< a plain file name inside the bake's folder
        std::vector<std::uint32_t> fibers;  ///< scene fiber numbers, in the shard's order
    };
    std::uint64_t fiberCount = 0, nodeCount = 0, frameCount = 0;
    double timeStep = 0;
    std::vector<Shard> shards;  ///< together they hold every fiber exactly once
};
/// Parses and checks a manifest's text (at most kMaxSceneFileBytes x 4, JSON nested at most 64
/// levels); nullopt with `error` naming the key that is wrong otherwise.
[[nodiscard]] std::optional<BakeManifest> readBakeManifest(std::string_view text,
                                                           std::string& error);

/// Reads the header from a whole binary recording (`bytes`, often mapped from the file); nullopt
/// with `error` (what is wrong, in a reader's words) for anything else.
[[nodiscard]] std::optional<SimulationFileHeader> readSimulationHeader(
    std::span<const unsigned char> bytes, std::string& error);

}  // namespace anemone
