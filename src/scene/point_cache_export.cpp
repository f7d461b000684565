// PC2 point caches and the OBJ mesh beside them (anemone/point_cache.hpp).
#include <anemone/export.hpp>
#include <anemone/point_cache.hpp>
#include <anemone/skin.hpp>

#include <fmt/format.h>

#include <array>
#include <bit>
#include <climits>
#include <iterator>
#include <optional>
#include <utility>

namespace anemone {

// PC2 is little-endian, written here as the host's bytes.
static_assert(std::endian::native == std::endian::little);

namespace {
constexpr std::uint64_t kSampleCountOffset = 28;  // after magic[12], version, count, start, rate
}

PointCacheWriter::PointCacheWriter(std::filesystem::path target, std::uint32_t vertexCount,
                                   float startFrame, float sampleRate, OutputFile::Staging staging)
    : file_(std::move(target), staging), vertexCount_(vertexCount) {
    if (vertexCount > std::uint32_t(INT32_MAX)) {
        file_.fail(fmt::format("{} vertices; PC2 counts them in 32 signed bits, at most {}",
                               vertexCount, INT32_MAX));
        return;
    }
    const std::array<char, 12> magic{'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
    file_.write(magic.data(), magic.size());
    file_.writeValue(std::int32_t{1});
    file_.writeValue(std::int32_t(vertexCount));
    file_.writeValue(startFrame);
    file_.writeValue(sampleRate);
    file_.writeValue(std::int32_t{0});  // the sample count, set by commit()
}

bool PointCacheWriter::append(std::span<const float> xyz) {
    if (!ok()) return false;
    if (xyz.size() != 3 * std::size_t(vertexCount_)) {
        return file_.fail(fmt::format("a frame of {} floats for a cache of {} vertices (wants {})",
                                      xyz.size(), vertexCount_, 3 * std::size_t(vertexCount_)));
    }
    if (samples_ == std::uint32_t(INT32_MAX)) return file_.fail("more frames than PC2 can count");
    if (!file_.write(xyz.data(), xyz.size_bytes())) return false;
    ++samples_;
    return true;
}

bool PointCacheWriter::commit(std::string& error) {
    const auto count = std::int32_t(samples_);
    file_.writeAt(kSampleCountOffset, &count, sizeof count);
    return file_.commit(error);
}

namespace {

// OBJ text of a mesh into `file`, in pieces of about a megabyte.
void writeObj(OutputFile& file, std::span<const float> xyz,
              std::span<const std::uint32_t> triangles) {
    std::string text = fmt::format("# anemone skin, {} vertices, {} triangles; z up, metres\n",
                                   xyz.size() / 3, triangles.size() / 3);
    const auto flush = [&](bool last) {
        if (text.size() > (1u << 20) || last) {
            file.write(text.data(), text.size());
            text.clear();
        }
    };
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
        fmt::format_to(std::back_inserter(text), "v {} {} {}\n", xyz[i], xyz[i + 1], xyz[i + 2]);
        flush(false);
    }
    for (std::size_t i = 0; i + 2 < triangles.size(); i += 3) {
        fmt::format_to(std::back_inserter(text), "f {} {} {}\n", triangles[i] + 1,
                       triangles[i + 1] + 1, triangles[i + 2] + 1);
        flush(false);
    }
    flush(true);
}

}  // namespace

bool writeObjMesh(const std::filesystem::path& path, std::span<const float> xyz,
                  std::span<const std::uint32_t> triangles, std::string& error,
                  OutputFile::Staging staging) {
    OutputFile file(path, staging);
    writeObj(file, xyz, triangles);
    return file.commit(error);
}

namespace {

// The skin's vertices as one flat float array, for the cache and the OBJ.
std::span<const float> flat(const skin::Mesh& mesh) {
    return {&mesh.positions.data()->x, 3 * mesh.positions.size()};
}

// The PC2 format as an AnimationExporter: the rest mesh at begin, a cache sample per key, both
// files committed together at the end.
class PointCacheExporter final : public AnimationExporter {
public:
    PointCacheExporter(const PointCacheExportSettings& exportSettings,
                       PointCacheExportStats& exportStats, const std::filesystem::path& cachePath,
                       const std::filesystem::path& meshPath, OutputFile::Staging staging)
        : settings(exportSettings),
          stats(exportStats),
          cacheTarget(cachePath),
          meshFile(meshPath, staging),
          outputStaging(staging) {}

    void begin(const World& world, const KeySchedule& schedule) override {
        builder.emplace(world, skin::SkinSettings{settings.ringVertices, 0});
        mesh = builder->build(world);
        stats.vertices = mesh.positions.size();
        stats.triangles = mesh.indices.size() / 3;
        stats.frameInterval = schedule.keyInterval();
        writeObj(meshFile, flat(mesh), mesh.indices);
        cache.emplace(cacheTarget, std::uint32_t(mesh.positions.size()), 0.0f, 1.0f, outputStaging);
    }

    void key(const World& world) override {
        builder->update(world, mesh);
        cache->append(flat(mesh));
    }

    bool finish(const World&, const std::filesystem::path&, std::string& error) override {
        if (!cache->commit(error) || !meshFile.commit(error)) return false;
        stats.frames = cache->sampleCount();
        stats.bytes = 32 + stats.frames * stats.vertices * 12;
        return true;
    }

private:
    const PointCacheExportSettings& settings;
    PointCacheExportStats& stats;
    std::filesystem::path cacheTarget;
    OutputFile meshFile;
    OutputFile::Staging outputStaging;
    std::optional<skin::SkinBuilder> builder;
    std::optional<PointCacheWriter> cache;
    skin::Mesh mesh;
};

}  // namespace

bool exportPointCache(World& world, const PointCacheExportSettings& settings,
                      const std::filesystem::path& cachePath, const std::filesystem::path& meshPath,
                      PointCacheExportStats& stats, std::string& error,
                      OutputFile::Staging staging) {
    PointCacheExporter exporter(settings, stats, cachePath, meshPath, staging);
    const KeySchedule schedule =
        keySchedule(settings.duration, settings.fps, world.settings().solver.timeStep);
    return exportAnimation(world, exporter, schedule, cachePath, error, settings.progress);
}

}  // namespace anemone
