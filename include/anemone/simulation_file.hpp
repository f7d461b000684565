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

}  // namespace anemone
