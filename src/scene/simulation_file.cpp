// Run recordings (anemone/simulation_file.hpp, docs/simulate-format.md).
#include <anemone/scene.hpp>
#include <anemone/simulation_file.hpp>

#include <fmt/format.h>

#include <bit>
#include <iterator>
#include <utility>

namespace anemone {

namespace {
/// The header counts fibers in 32 bits.
constexpr std::size_t kMaxFibersPerRecording = 0xffffffffu;
}  // namespace

static_assert(std::endian::native == std::endian::little, "the binary layout is little-endian");

SimulationFileWriter::Format SimulationFileWriter::formatFor(const std::filesystem::path& path) {
    return path.extension() == ".csv" ? Format::Csv : Format::Binary;
}

std::optional<std::string> SimulationFileWriter::layoutProblem(const std::vector<int>& nodeCounts) {
    if (nodeCounts.size() > kMaxFibersPerRecording) {
        return fmt::format("{} fibers; a recording holds at most {}", nodeCounts.size(),
                           kMaxFibersPerRecording);
    }
    for (std::size_t f = 0; f < nodeCounts.size(); ++f) {
        if (nodeCounts[f] < 1 || std::size_t(nodeCounts[f]) > kMaxNodesPerFiber) {
            return fmt::format("node_counts[{}] = {}: a fiber has 1 to {} nodes", f, nodeCounts[f],
                               kMaxNodesPerFiber);
        }
    }
    return std::nullopt;
}

SimulationFileWriter::SimulationFileWriter(std::filesystem::path target, Format format,
                                           std::vector<int> nodeCounts, std::uint32_t frameCount,
                                           double timeStep, OutputFile::Staging staging)
    : file_(std::move(target), staging),
      format_(format),
      nodeCounts_(std::move(nodeCounts)),
      frameCount_(frameCount) {
    if (const auto problem = layoutProblem(nodeCounts_)) {
        file_.fail(*problem);
        nodeCounts_.clear();
        return;
    }
    for (int n : nodeCounts_) nodes_ += std::size_t(n);
    if (format_ == Format::Csv) {
        const std::string_view header = "step,time,fiber,node,x,y,z\n";
        file_.write(header.data(), header.size());
        return;
    }
    file_.write("ANEMSIM", 8);  // 7 characters and the terminating zero
    file_.writeValue(std::uint32_t{1});
    file_.writeValue(std::uint32_t(nodeCounts_.size()));
    file_.writeValue(std::uint64_t(nodes_));
    file_.writeValue(frameCount_);
    file_.writeValue(std::uint32_t{0});
    file_.writeValue(timeStep);
    for (int n : nodeCounts_) file_.writeValue(std::uint32_t(n));
}

bool SimulationFileWriter::frame(std::uint64_t step, double time, std::span<const Vec3> positions) {
    if (!ok()) return false;
    if (positions.size() != nodes_) {
        return file_.fail(
            fmt::format("a frame of {} nodes for a recording of {}", positions.size(), nodes_));
    }
    if (framesWritten_ == frameCount_) {
        return file_.fail(fmt::format("more than the {} frames announced", frameCount_));
    }
    if (format_ == Format::Binary) {
        static_assert(sizeof(Vec3) == 3 * sizeof(double));
        file_.writeValue(step);
        file_.writeValue(time);
        file_.write(positions.data(), positions.size_bytes());
    } else {
        std::string text;
        std::size_t node = 0;
        for (std::size_t f = 0; f < nodeCounts_.size(); ++f) {
            for (int i = 0; i < nodeCounts_[f]; ++i, ++node) {
                const Vec3 p = positions[node];
                fmt::format_to(std::back_inserter(text),
                               "{},{:.17g},{},{},{:.17g},{:.17g},{:.17g}\n", step, time, f, i, p.x,
                               p.y, p.z);
            }
            if (text.size() > (1u << 20) || f + 1 == nodeCounts_.size()) {
                file_.write(text.data(), text.size());
                text.clear();
            }
        }
    }
    framesWritten_ += ok() ? 1 : 0;
    return ok();
}

bool SimulationFileWriter::frame(std::uint64_t step, const World& world) {
    scratch_.resize(world.totalNodeCount());
    world.copyAllNodePositions(scratch_);
    return frame(step, world.time(), scratch_);
}

bool SimulationFileWriter::commit(std::string& error) {
    if (ok() && framesWritten_ != frameCount_) {
        file_.fail(
            fmt::format("{} frames written of the {} announced", framesWritten_, frameCount_));
    }
    return file_.commit(error);
}

}  // namespace anemone
