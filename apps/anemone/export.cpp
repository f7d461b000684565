// anemone export SCENE -o OUT.glb: an animated glTF 2.0 binary of the seascape
// (anemone/gltf_export.hpp, docs/decisions/0004-gltf-export.md).
#include <anemone/gltf_export.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "common.hpp"
#include "outputs.hpp"

namespace anemone::cli {

void addExportCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "export",
        "Export the seascape, animated, as a binary glTF 2.0 file (.glb): skinned "
        "fiber tubes, terrain, rocks and fish");
    struct Options {
        std::string scene, out;
        long long frames = -1;
        double duration = -1.0, fps = 10.0;
        int threads = 0;
        SceneFlags sceneFlags;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("scene", o->scene, "Scene file (.toml)")->required();
    cmd->add_option("-o,--out", o->out, "Output .glb")->required();
    auto* frames = cmd->add_option("--frames,-n", o->frames, "Number of keyframes")
                       ->check(numberIn(2LL, 1000000LL));
    cmd->add_option("--duration,-d", o->duration, "Seconds of animation (default: the scene's)")
        ->check(numberIn(0.0, 1e5))
        ->excludes(frames);
    cmd->add_option("--fps", o->fps,
                    "Keyframes per second (default 10; keys fall on solver steps, so at most "
                    "1 / time_step)")
        ->check(numberIn(0.01, 240.0));
    cmd->add_option("--threads,-j", o->threads, "Worker threads (0 = all cores)")
        ->check(numberIn(0, 1024));
    addSceneFlags(*cmd, o->sceneFlags);
    cmd->callback([o] {
        if (o->out.size() < 4 || o->out.substr(o->out.size() - 4) != ".glb") {
            std::cerr << fmt::format("{}: error: the output must be a .glb file\n", o->out);
            exitCode() = kExitBadInput;
            return;
        }
        auto scene = loadSceneOrReport(o->scene, o->sceneFlags);
        if (!scene) return;  // reported, exit code 2
        RunOutputs outputs(scene->sources);
        std::string error;
        const auto out = outputs.file(o->out, error);
        if (!out) {
            std::cerr << fmt::format("{}: error: {}\n", o->out, error);
            exitCode() = kExitBadInput;
            return;
        }
        GltfExportSettings settings;
        settings.fps = o->fps;
        settings.duration = o->duration >= 0.0 ? o->duration : scene->duration;
        if (o->frames > 0) settings.duration = double(o->frames - 1) / o->fps;
        const auto keys = static_cast<std::uint64_t>(settings.duration * settings.fps) + 2;
        const SceneCost cost = estimateCost(scene->world);
        if (!fitsMemoryBudget(o->scene, o->sceneFlags, cost, cost.exportBytes(keys),
                              "an export of this scene")) {
            exitCode() = kExitBadInput;
            return;
        }
        scene->world.settings.solver.threads = o->threads;
        World world(scene->world);
        warnIfLong(o->scene, scene->world, settings.duration / world.settings().solver.timeStep);
        GltfExportStats stats;
        if (!exportGltf(world, settings, *out, stats, error) || !outputs.commit(error)) {
            std::cerr << fmt::format("{}: error: {}\n", o->out, error);
            exitCode() = kExitFailure;
            return;
        }
        fmt::print(
            "exported {}: {} nodes ({} joints), {} meshes, {} vertices, {} triangles; "
            "animation {:g} s, {} keys every {:g} s; {} bytes\n",
            o->out, stats.nodes, stats.joints, stats.meshes, stats.vertices, stats.triangles,
            stats.duration, stats.keys, stats.keyInterval, stats.bytes);
    });
}

}  // namespace anemone::cli
