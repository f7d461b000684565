// anemone export SCENE -o OUT: the seascape over time, in the format the output's extension names:
// .glb, an animated glTF 2.0 binary (anemone/gltf_export.hpp, docs/decisions/0004-gltf-export.md);
// .pc2, the skin as a point cache with its mesh beside it as .obj (anemone/point_cache.hpp).
#include <anemone/gltf_export.hpp>
#include <anemone/point_cache.hpp>

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "common.hpp"
#include "outputs.hpp"

namespace anemone::cli {

void addExportCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "export",
        "Export the seascape over time; the output's extension picks the format: .glb (animated "
        "glTF 2.0: skinned fiber tubes, terrain, rocks and fish) or .pc2 (the fibers' skin as a "
        "point cache, with its mesh as OUT.obj beside it, for Blender's Mesh Cache modifier, "
        "3ds Max and Houdini)");
    struct Options {
        std::string scene, out;
        long long frames = -1;
        double duration = -1.0, fps = 10.0;
        int threads = 0;
        SceneFlags sceneFlags;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("scene", o->scene, "Scene file (.toml)")->required();
    cmd->add_option("-o,--out", o->out, "Output file: .glb or .pc2")->required();
    auto* frames = cmd->add_option("--frames,-n", o->frames, "Number of keyframes")
                       ->check(numberIn(2LL, 1000000LL));
    cmd->add_option("--duration,-d", o->duration, "Seconds of animation (default: the scene's)")
        ->check(numberIn(0.0, 1e5))
        ->excludes(frames);
    cmd->add_option("--fps", o->fps,
                    "Keyframes (.glb) or cache frames (.pc2) per second (default 10; keys fall on "
                    "solver steps, so at most 1 / time_step)")
        ->check(numberIn(0.01, 240.0));
    addThreadsOption(*cmd, o->threads);
    addSceneFlags(*cmd, o->sceneFlags);
    cmd->callback([o] {
        const std::string format = std::filesystem::path(o->out).extension().string();
        if (format != ".glb" && format != ".pc2") {
            std::cerr << fmt::format(
                "{}: error: unknown export format '{}'; use .glb (glTF 2.0) or .pc2 (point cache "
                "+ .obj mesh)\n",
                o->out, format);
            exitCode() = kExitBadInput;
            return;
        }
        auto scene = loadSceneOrReport(o->scene, o->sceneFlags);
        if (!scene) return;  // reported, exit code 2
        if (const std::string problem = format == ".glb" ? gltfExportProblem(scene->world) : "";
            !problem.empty()) {
            std::cerr << fmt::format("{}: error: {}\n", o->scene, problem);
            exitCode() = kExitBadInput;
            return;
        }
        RunOutputs outputs(scene->sources);
        std::string error;
        const std::string meshTarget =
            std::filesystem::path(o->out).replace_extension(".obj").string();
        const auto out = outputs.file(o->out, error);
        const auto mesh = out && format == ".pc2" ? outputs.file(meshTarget, error) : out;
        if (!out || !mesh) {
            std::cerr << fmt::format("{}: error: {}\n", out ? meshTarget : o->out, error);
            exitCode() = kExitBadInput;
            return;
        }
        double duration = o->duration >= 0.0 ? o->duration : scene->duration;
        if (o->frames > 0) duration = double(o->frames - 1) / o->fps;
        const auto keys = static_cast<std::uint64_t>(duration * o->fps) + 2;
        const SceneCost cost = estimateCost(scene->world);
        if (!fitsMemoryBudget(o->scene, o->sceneFlags, cost, cost.exportBytes(keys),
                              "an export of this scene")) {
            exitCode() = kExitBadInput;
            return;
        }
        scene->world.settings.solver.threads = o->threads;
        World world(scene->world);
        warnIfLong(o->scene, scene->world, duration / world.settings().solver.timeStep);
        std::string summary;
        bool written = false;
        const auto started = std::chrono::steady_clock::now();
        const auto progress = [&](long long done, long long total) {
            showProgress(
                "export", done, total,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(),
                format == ".glb" ? "keys" : "frames");
        };
        if (format == ".glb") {
            GltfExportSettings settings;
            settings.fps = o->fps;
            settings.duration = duration;
            settings.progress = progress;
            GltfExportStats stats;
            written = exportGltf(world, settings, *out, stats, error);
            summary = fmt::format(
                "{} nodes ({} joints), {} meshes, {} vertices, {} triangles; animation {:g} s, {} "
                "keys ({} a solver step apart at the start, then every {:g} s), {} channels; {} "
                "bytes",
                stats.nodes, stats.joints, stats.meshes, stats.vertices, stats.triangles,
                stats.duration, stats.keys, stats.denseKeys, stats.keyInterval, stats.channels,
                stats.bytes);
        } else {
            PointCacheExportSettings settings;
            settings.fps = o->fps;
            settings.duration = duration;
            settings.progress = progress;
            PointCacheExportStats stats;
            // RunOutputs stages both files and commits them together.
            written = exportPointCache(world, settings, *out, *mesh, stats, error,
                                       OutputFile::Staging::Direct);
            summary =
                fmt::format("{} vertices, {} triangles (mesh {}); {} frames every {:g} s; {} bytes",
                            stats.vertices, stats.triangles, meshTarget, stats.frames,
                            stats.frameInterval, stats.bytes);
        }
        if (!written || !outputs.commit(error)) {
            std::cerr << fmt::format("{}: error: {}\n", o->out, error);
            exitCode() = kExitFailure;
            return;
        }
        fmt::print("exported {}: {}\n", o->out, summary);
    });
}

}  // namespace anemone::cli
