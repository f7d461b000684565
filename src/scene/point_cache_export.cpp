// PC2 point caches and the OBJ mesh beside them (anemone/point_cache.hpp).
#include <anemone/export.hpp>
#include <anemone/point_cache.hpp>
#include <anemone/skin.hpp>

#include <fmt/format.h>

#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include "../io/replace_file.hpp"

namespace anemone {

// PC2 is little-endian, written here as the host's bytes.
static_assert(std::endian::native == std::endian::little);

namespace {

constexpr std::size_t kSampleCountOffset = 28;  // after magic[12], version, count, start, rate

template <class T>
void put(std::vector<char>& out, T value) {
    const auto* bytes = reinterpret_cast<const char*>(&value);
    out.insert(out.end(), bytes, bytes + sizeof(T));
}

}  // namespace

PointCacheWriter::PointCacheWriter(std::filesystem::path target, std::uint32_t vertexCount,
                                   float startFrame, float sampleRate)
    : target_(std::move(target)), vertexCount_(vertexCount) {
    // A number per writer: two writers of one target in one process must not share a temporary.
    static std::atomic<unsigned> writers{0};
    temporary_ = detail::temporaryBeside(target_, fmt::format(".{}", writers++));
    file_ = std::fopen(temporary_.c_str(), "wb");
    if (!file_) {
        fail(fmt::format("cannot write beside it: {}", std::strerror(errno)));
        return;
    }
    std::vector<char> header;
    const std::array<char, 12> magic{'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
    header.insert(header.end(), magic.begin(), magic.end());
    put<std::int32_t>(header, 1);
    put<std::int32_t>(header, std::int32_t(vertexCount));
    put<float>(header, startFrame);
    put<float>(header, sampleRate);
    put<std::int32_t>(header, 0);  // the sample count, set by commit()
    if (std::fwrite(header.data(), 1, header.size(), file_) != header.size()) {
        fail(std::strerror(errno));
    }
}

PointCacheWriter::~PointCacheWriter() {
    if (file_) std::fclose(file_);
    if (!committed_) detail::discardTemporary(temporary_);
}

bool PointCacheWriter::fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
    return false;
}

bool PointCacheWriter::append(std::span<const float> xyz) {
    if (!ok()) return false;
    if (xyz.size() != 3 * std::size_t(vertexCount_)) {
        return fail(fmt::format("a frame of {} floats for a cache of {} vertices (wants {})",
                                xyz.size(), vertexCount_, 3 * std::size_t(vertexCount_)));
    }
    if (samples_ == std::uint32_t(INT32_MAX)) return fail("more frames than PC2 can count");
    if (std::fwrite(xyz.data(), sizeof(float), xyz.size(), file_) != xyz.size()) {
        return fail(std::strerror(errno));
    }
    ++samples_;
    return true;
}

bool PointCacheWriter::commit(std::string& error) {
    if (ok() && file_) {
        const auto count = std::int32_t(samples_);
        if (std::fseek(file_, long(kSampleCountOffset), SEEK_SET) != 0 ||
            std::fwrite(&count, sizeof count, 1, file_) != 1) {
            fail(std::strerror(errno));
        }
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

bool writeObjMesh(const std::filesystem::path& path, std::span<const float> xyz,
                  std::span<const std::uint32_t> triangles, std::string& error) {
    const std::filesystem::path temporary = detail::temporaryBeside(path);
    std::FILE* file = std::fopen(temporary.c_str(), "w");
    bool ok = file != nullptr;
    if (ok) {
        fmt::print(file, "# anemone skin, {} vertices, {} triangles; z up, metres\n",
                   xyz.size() / 3, triangles.size() / 3);
        for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
            fmt::print(file, "v {} {} {}\n", xyz[i], xyz[i + 1], xyz[i + 2]);
        }
        for (std::size_t i = 0; i + 2 < triangles.size(); i += 3) {
            fmt::print(file, "f {} {} {}\n", triangles[i] + 1, triangles[i + 1] + 1,
                       triangles[i + 2] + 1);
        }
        ok = std::ferror(file) == 0;
        ok = std::fclose(file) == 0 && ok;
    }
    if (!ok) {
        error = std::strerror(errno);
        detail::discardTemporary(temporary);
        return false;
    }
    return detail::replaceWith(temporary, path, error);
}

namespace {

// The skin's vertices as one flat float array, for the cache and the OBJ.
std::span<const float> flat(const skin::Mesh& mesh) {
    return {&mesh.positions.data()->x, 3 * mesh.positions.size()};
}

// The PC2 format as an AnimationExporter: the rest mesh at begin, a cache sample per key.
class PointCacheExporter final : public AnimationExporter {
public:
    PointCacheExporter(const PointCacheExportSettings& exportSettings,
                       PointCacheExportStats& exportStats, const std::filesystem::path& pc2Path,
                       std::filesystem::path objPath)
        : settings(exportSettings),
          stats(exportStats),
          cachePath(pc2Path),
          meshPath(std::move(objPath)) {}

    void begin(const World& world, const KeySchedule& schedule) override {
        builder.emplace(world, skin::SkinSettings{settings.ringVertices, 0});
        mesh = builder->build(world);
        stats.vertices = mesh.positions.size();
        stats.triangles = mesh.indices.size() / 3;
        stats.frameInterval = schedule.keyInterval();
        haveMesh = writeObjMesh(meshPath, flat(mesh), mesh.indices, meshError);
        cache.emplace(cachePath, std::uint32_t(mesh.positions.size()));
    }

    void key(const World& world) override {
        builder->update(world, mesh);
        cache->append(flat(mesh));
    }

    bool finish(const World&, const std::filesystem::path&, std::string& error) override {
        if (!haveMesh) {
            error = fmt::format("{}: {}", meshPath.string(), meshError);
            return false;
        }
        if (!cache->commit(error)) return false;
        stats.frames = cache->sampleCount();
        stats.bytes = 32 + stats.frames * stats.vertices * 12;
        return true;
    }

private:
    const PointCacheExportSettings& settings;
    PointCacheExportStats& stats;
    std::filesystem::path cachePath, meshPath;
    std::optional<skin::SkinBuilder> builder;
    skin::Mesh mesh;
    std::optional<PointCacheWriter> cache;
    bool haveMesh = false;
    std::string meshError;
};

}  // namespace

bool exportPointCache(World& world, const PointCacheExportSettings& settings,
                      const std::filesystem::path& cachePath, const std::filesystem::path& meshPath,
                      PointCacheExportStats& stats, std::string& error) {
    PointCacheExporter exporter(settings, stats, cachePath, meshPath);
    const KeySchedule schedule =
        keySchedule(settings.duration, settings.fps, world.settings().solver.timeStep);
    return exportAnimation(world, exporter, schedule, cachePath, error);
}

}  // namespace anemone
