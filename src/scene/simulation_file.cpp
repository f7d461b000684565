// Run recordings (anemone/simulation_file.hpp, docs/simulate-format.md).
#include <anemone/simulation_file.hpp>

#include <fmt/format.h>

#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <utility>

#include "../io/replace_file.hpp"

namespace anemone {

static_assert(std::endian::native == std::endian::little, "the binary layout is little-endian");

namespace {

template <class T>
bool writeRaw(std::FILE* file, const T& value) {
    return std::fwrite(&value, sizeof(T), 1, file) == 1;
}

}  // namespace

SimulationFileWriter::Format SimulationFileWriter::formatFor(const std::filesystem::path& path) {
    return path.extension() == ".csv" ? Format::Csv : Format::Binary;
}

SimulationFileWriter::SimulationFileWriter(std::filesystem::path target, Format format,
                                           std::vector<int> nodeCounts, std::uint32_t frameCount,
                                           double timeStep)
    : target_(std::move(target)), format_(format), nodeCounts_(std::move(nodeCounts)),
      frameCount_(frameCount) {
    for (int n : nodeCounts_) nodes_ += std::size_t(n);
    static std::atomic<unsigned> writers{0};  // one temporary per writer, even of one target
    temporary_ = detail::temporaryBeside(target_, fmt::format(".{}", writers++));
    file_ = std::fopen(temporary_.c_str(), "wb");
    if (!file_) {
        fail(fmt::format("cannot write beside it: {}", std::strerror(errno)));
        return;
    }
    bool written = true;
    if (format_ == Format::Csv) {
        written = std::fputs("step,time,fiber,node,x,y,z\n", file_) >= 0;
    } else {
        written = std::fwrite("ANEMSIM", 1, 8, file_) == 8 &&  // 7 characters and the zero
                  writeRaw(file_, std::uint32_t{1}) &&
                  writeRaw(file_, std::uint32_t(nodeCounts_.size())) &&
                  writeRaw(file_, std::uint64_t(nodes_)) && writeRaw(file_, frameCount_) &&
                  writeRaw(file_, std::uint32_t{0}) && writeRaw(file_, timeStep);
        for (int n : nodeCounts_) written = written && writeRaw(file_, std::uint32_t(n));
    }
    if (!written) fail(std::strerror(errno));
}

SimulationFileWriter::~SimulationFileWriter() {
    if (file_) std::fclose(file_);
    if (!committed_) detail::discardTemporary(temporary_);
}

bool SimulationFileWriter::fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
    return false;
}

bool SimulationFileWriter::frame(std::uint64_t step, double time, std::span<const Vec3> positions) {
    if (!ok()) return false;
    if (positions.size() != nodes_) {
        return fail(fmt::format("a frame of {} nodes for a recording of {}", positions.size(),
                                nodes_));
    }
    if (framesWritten_ == frameCount_) {
        return fail(fmt::format("more than the {} frames announced", frameCount_));
    }
    bool written = true;
    if (format_ == Format::Binary) {
        static_assert(sizeof(Vec3) == 3 * sizeof(double));
        written = writeRaw(file_, step) && writeRaw(file_, time) &&
                  std::fwrite(positions.data(), sizeof(Vec3), positions.size(), file_) ==
                      positions.size();
    } else {
        std::string text;
        std::size_t node = 0;
        for (std::size_t f = 0; f < nodeCounts_.size() && written; ++f) {
            for (int i = 0; i < nodeCounts_[f]; ++i, ++node) {
                const Vec3 p = positions[node];
                fmt::format_to(std::back_inserter(text), "{},{:.17g},{},{},{:.17g},{:.17g},{:.17g}\n",
                               step, time, f, i, p.x, p.y, p.z);
            }
            if (text.size() > (1u << 20) || f + 1 == nodeCounts_.size()) {
                written = std::fwrite(text.data(), 1, text.size(), file_) == text.size();
                text.clear();
            }
        }
    }
    if (!written) return fail(std::strerror(errno));
    ++framesWritten_;
    return true;
}

bool SimulationFileWriter::frame(std::uint64_t step, const World& world) {
    scratch_.resize(world.totalNodeCount());
    world.copyAllNodePositions(scratch_);
    return frame(step, world.time(), scratch_);
}

bool SimulationFileWriter::commit(std::string& error) {
    if (ok() && framesWritten_ != frameCount_) {
        fail(fmt::format("{} frames written of the {} announced", framesWritten_, frameCount_));
    }
    if (file_ && std::fclose(file_) != 0) fail(std::strerror(errno));
    file_ = nullptr;
    if (!ok()) {
        error = error_;
        detail::discardTemporary(temporary_);
        return false;
    }
    if (!detail::replaceWith(temporary_, target_, error)) return false;
    committed_ = true;
    return true;
}

}  // namespace anemone
