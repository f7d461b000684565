// anemone check SCENE: validate a scene and print one summary line.
#include <fmt/format.h>

#include <algorithm>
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
    // What the water flows over (docs/flow.md), in a few words.
    const auto seabedSummary = [](const WorldDesc& world) -> std::string {
        const Seabed& seabed = world.field.seabed;
        if (!seabed.shapesTheFlow()) return "the open sea (no terrain or rocks the water knows)";
        const SeabedSettings& s = seabed.settings;
        std::string text = s.flow == SeabedFlow::Solid
                               ? fmt::format("a solid seabed ({}{} rocks)",
                                             world.obstacles.terrain ? "a terrain, " : "",
                                             world.obstacles.rocks.size())
                               : std::string("an open seabed");
        if (s.boundaryLayer == BoundaryLayer::Log && world.obstacles.terrain) {
            text += fmt::format(", a log layer {:g} m high over z0 = {:g} mm", s.layerHeight,
                                1e3 * s.roughness);
        }
        if (const Canopy* canopy = seabed.canopy.get(); canopy && !canopy->empty()) {
            std::size_t standing = 0;
            double densest = 0.0, tallest = 0.0;
            for (std::size_t c = 0; c < canopy->height.size(); ++c) {
                if (!(canopy->height[c] > 0.0)) continue;
                ++standing;
                densest = std::max(densest, canopy->shelter[c] / Canopy::kShelterPerFrontalDrag);
                tallest = std::max(tallest, canopy->height[c]);
            }
            text += fmt::format(
                ", a canopy in {} of {} columns {:g} m wide, up to {:.2g} m high, C_D a h up to "
                "{:.2g}",
                standing, canopy->height.size(), canopy->columnSize, tallest, densest);
        }
        return text;
    };
    auto options = std::make_shared<Options>();
    cmd->add_option("scene", options->scene, "Scene file (.toml)")->required();
    addSceneFlags(*cmd, options->sceneFlags);
    cmd->callback([options, seabedSummary] {
        const auto scene = loadSceneOrReport(options->scene, options->sceneFlags);
        if (!scene) return;  // reported, exit code 2
        const SceneCost cost = estimateCost(scene->world);
        std::array<int, enumeratorCount<SingularityKind>()> kinds{};
        for (const Singularity& s : scene->world.field.singularities)
            ++kinds[static_cast<std::size_t>(s.kind)];
        const auto count = [&](SingularityKind kind) {
            return kinds[static_cast<std::size_t>(kind)];
        };
        const double steps = scene->duration / scene->world.settings.solver.timeStep;
        fmt::print(
            "{}: ok: {} fibers, {} nodes, {} singularities ({} sources, {} holes, {} whirlwinds, "
            "{} directional), {} carriers, duration {:g} s; {}; skin {} vertices, {} triangles; "
            "estimated run: {} MiB ({} MiB more to render), {:.3g} node updates a step, "
            "{:.3g} steps, {:.3g} s or more at {:.0e} node updates/s\n",
            options->scene, scene->world.fibers.size(), cost.nodes,
            scene->world.field.singularities.size(), count(SingularityKind::Source),
            count(SingularityKind::Hole), count(SingularityKind::Whirlwind),
            count(SingularityKind::Directional), scene->world.field.carriers.size(),
            scene->duration, seabedSummary(scene->world), cost.skinVertices, cost.skinTriangles,
            mebibytes(cost.memoryBytes), mebibytes(cost.renderBytes), cost.nodeUpdatesPerStep,
            steps, cost.nodeUpdatesPerStep * steps / kNodeUpdatesPerSecond, kNodeUpdatesPerSecond);
        warnIfLong(options->scene, scene->world, steps);
    });
}

}  // namespace anemone::cli
