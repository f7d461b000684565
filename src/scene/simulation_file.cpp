// Run recordings (anemone/simulation_file.hpp, docs/simulate-format.md).
#include <anemone/scene.hpp>
#include <anemone/simulation_file.hpp>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include <bit>
#include <cstring>
#include <iterator>
#include <utility>

#include "skeleton_import.hpp"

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

namespace {

template <class T>
T readLittleEndian(std::span<const unsigned char> bytes, std::size_t at) {
    T value;
    std::memcpy(&value, bytes.data() + at, sizeof(T));  // the host is little-endian (above)
    return value;
}

}  // namespace

std::optional<SimulationFileHeader> readSimulationHeader(std::span<const unsigned char> bytes,
                                                         std::string& error) {
    constexpr std::size_t kFixedBytes = 40;
    if (bytes.size() < kFixedBytes) {
        error = fmt::format("{} bytes, shorter than the 40-byte header", bytes.size());
        return std::nullopt;
    }
    if (std::memcmp(bytes.data(), "ANEMSIM", 8) != 0) {
        error = "not an anemone simulation file (no ANEMSIM magic)";
        return std::nullopt;
    }
    if (const auto version = readLittleEndian<std::uint32_t>(bytes, 8); version != 1) {
        error = fmt::format("format version {}, this reader knows 1", version);
        return std::nullopt;
    }
    const auto fibers = readLittleEndian<std::uint32_t>(bytes, 12);
    SimulationFileHeader header;
    header.nodeCount = readLittleEndian<std::uint64_t>(bytes, 16);
    header.frameCount = readLittleEndian<std::uint32_t>(bytes, 24);
    header.timeStep = readLittleEndian<double>(bytes, 32);
    header.framesOffset = kFixedBytes + 4 * std::uint64_t(fibers);
    if (header.framesOffset > bytes.size()) {
        error = fmt::format("the header announces {} fibers, more than its {} bytes hold", fibers,
                            bytes.size());
        return std::nullopt;
    }
    std::uint64_t sum = 0;
    header.nodeCounts.resize(fibers);
    for (std::uint32_t f = 0; f < fibers; ++f) {
        header.nodeCounts[f] = readLittleEndian<std::uint32_t>(bytes, kFixedBytes + 4 * f);
        if (header.nodeCounts[f] < 1) {
            error = fmt::format("fiber {} has no nodes", f);
            return std::nullopt;
        }
        sum += header.nodeCounts[f];
    }
    if (sum != header.nodeCount) {
        error = fmt::format("the header's node counts add up to {}, it announces {} nodes", sum,
                            header.nodeCount);
        return std::nullopt;
    }
    // Every product checked, so that no hostile count wraps: the size must be exactly it.
    std::uint64_t frameBytes = 0, framesBytes = 0, total = 0;
    const bool fits = sum <= bytes.size() && !__builtin_mul_overflow(sum, 24u, &frameBytes) &&
                      !__builtin_add_overflow(frameBytes, 16u, &frameBytes) &&
                      !__builtin_mul_overflow(frameBytes, header.frameCount, &framesBytes) &&
                      !__builtin_add_overflow(framesBytes, header.framesOffset, &total);
    if (!fits || total != bytes.size()) {
        error = fits ? fmt::format("{} bytes, the header announces {}", bytes.size(), total)
                     : fmt::format("{} bytes, far fewer than the header announces", bytes.size());
        return std::nullopt;
    }
    header.frameBytes = frameBytes;
    return header;
}

namespace {

std::optional<BakeManifest> parseBakeManifest(std::string_view text, std::string& error) {
    constexpr std::size_t kMaxManifestBytes = 256u << 20;  // a million fibers' lists: tens of MB
    if (text.size() > kMaxManifestBytes) {
        error = fmt::format("{} bytes; a bake's manifest has at most {}", text.size(),
                            kMaxManifestBytes);
        return std::nullopt;
    }
    if (detail::jsonNestsDeeperThan(text, 64)) {
        error = "nests more than 64 levels deep; not a bake's manifest";
        return std::nullopt;
    }
    const nlohmann::json json = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (json.is_discarded()) {
        error = "not valid JSON";
        return std::nullopt;
    }
    const auto fail = [&](std::string message) -> std::optional<BakeManifest> {
        error = std::move(message);
        return std::nullopt;
    };
    const auto format = json.is_object() ? json.find("format") : json.end();
    if (format == json.end() || !format->is_string() ||
        format->get<std::string>() != "anemone-bake")
        return fail("not an anemone bake manifest (format is not \"anemone-bake\")");
    BakeManifest manifest;
    for (const auto& [key, target] : {std::pair{"fiber_count", &manifest.fiberCount},
                                      std::pair{"node_count", &manifest.nodeCount},
                                      std::pair{"frame_count", &manifest.frameCount}}) {
        const auto it = json.find(key);
        if (it == json.end() || !it->is_number_unsigned())
            return fail(fmt::format("{}: expected a whole number >= 0", key));
        *target = it->get<std::uint64_t>();
    }
    if (manifest.fiberCount > kMaxSceneNodes / 2)  // a fiber has 2 nodes or more
        return fail(fmt::format("fiber_count: more than the {} fibers a scene may have",
                                kMaxSceneNodes / 2));
    const auto timeStep = json.find("time_step");
    if (timeStep == json.end() || !timeStep->is_number() || !std::isfinite(timeStep->get<double>()))
        return fail("time_step: expected a finite number");
    manifest.timeStep = timeStep->get<double>();
    const auto shards = json.find("shards");
    if (shards == json.end() || !shards->is_array() || shards->empty())
        return fail("shards: expected a list of shards");
    std::vector<bool> seen(static_cast<std::size_t>(manifest.fiberCount), false);
    std::uint64_t listed = 0;
    for (std::size_t k = 0; k < shards->size(); ++k) {
        const nlohmann::json& shard = (*shards)[k];
        const auto file = shard.is_object() ? shard.find("file") : shard.end();
        const std::string name =
            file != shard.end() && file->is_string() ? file->get<std::string>() : "";
        if (name.empty() || name == "." || name == ".." ||
            name.find_first_of(std::string_view("/\\\0", 3)) != std::string::npos)
            return fail(fmt::format(
                "shards[{}].file: expected a plain file name inside the bake's folder", k));
        const auto fibers = shard.find("fibers");
        if (fibers == shard.end() || !fibers->is_array())
            return fail(fmt::format("shards[{}].fibers: expected a list of fiber numbers", k));
        BakeManifest::Shard out{name, {}};
        for (const nlohmann::json& fiber : *fibers) {
            if (!fiber.is_number_unsigned() || fiber.get<std::uint64_t>() >= manifest.fiberCount ||
                seen[fiber.get<std::size_t>()]) {
                return fail(fmt::format(
                    "shards[{}].fibers: fiber {} is out of range or in two shards", k,
                    fiber.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
            }
            seen[fiber.get<std::size_t>()] = true;
            out.fibers.push_back(fiber.get<std::uint32_t>());
        }
        listed += out.fibers.size();
        manifest.shards.push_back(std::move(out));
    }
    if (listed != manifest.fiberCount) {
        const auto missing = std::find(seen.begin(), seen.end(), false) - seen.begin();
        return fail(fmt::format("shards: fiber {} is in no shard", missing));
    }
    return manifest;
}

}  // namespace

std::optional<BakeManifest> readBakeManifest(std::string_view text, std::string& error) {
    // Every type is checked before it is read; this catches what a check may have missed, so that
    // a hostile manifest still gets a message, never an abort.
    try {
        return parseBakeManifest(text, error);
    } catch (const nlohmann::json::exception& e) {
        error = fmt::format("not a bake manifest: {}", e.what());
        return std::nullopt;
    }
}

}  // namespace anemone
