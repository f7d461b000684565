// anemone check SCENE: validate a scene and print one summary line.
#include <anemone/skin.hpp>

#include <fmt/format.h>

#include <array>

#include "common.hpp"

namespace anemone::cli {

void addCheckCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand("check",
                                   "Validate a scene file: print a one-line summary and "
                                   "exit 0, or print diagnostics and exit 2");
    struct Options {
        std::string scene;
        SceneFlags sceneFlags;
    };
    auto options = std::make_shared<Options>();
    cmd->add_option("scene", options->scene, "Scene file (.toml)")->required();
    addSceneFlags(*cmd, options->sceneFlags);
    cmd->callback([options] {
        const auto scene = loadSceneOrReport(options->scene, options->sceneFlags);
        if (!scene) {
            exitCode() = kExitBadInput;
            return;
        }
        std::size_t nodes = 0, vertices = 0, triangles = 0;
        for (const FiberDesc& f : scene->world.fibers) {
            nodes += f.restNodes.size();
            const skin::SkinCounts c =
                skin::skinCounts(f.look.skin, static_cast<int>(f.restNodes.size()), 8);
            vertices += c.vertices;
            triangles += c.triangles;
        }
        std::array<int, 4> kinds{};
        for (const Singularity& s : scene->world.field.singularities)
            ++kinds[static_cast<int>(s.kind)];
        const SceneCost cost = estimateCost(scene->world);
        const double steps = scene->duration / scene->world.settings.solver.timeStep;
        fmt::print(
            "{}: ok: {} fibers, {} nodes, {} singularities ({} sources, {} holes, {} whirlwinds, "
            "{} directional), {} carriers, duration {:g} s; skin {} vertices, {} triangles; "
            "estimated run: {} MiB, {:.3g} node updates a step, {:.3g} steps\n",
            options->scene, scene->world.fibers.size(), nodes,
            scene->world.field.singularities.size(), kinds[0], kinds[1], kinds[2], kinds[3],
            scene->world.field.carriers.size(), scene->duration, vertices, triangles,
            (cost.memoryBytes + (1u << 20) - 1) >> 20, cost.nodeUpdatesPerStep, steps);
        warnIfLong(options->scene, scene->world, steps);
    });
}

}  // namespace anemone::cli
