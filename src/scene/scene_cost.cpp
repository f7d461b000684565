// The cost model: what a scene needs, from its description, before anything is built.
#include <anemone/scene.hpp>
#include <anemone/skin.hpp>

#include <unistd.h>

namespace anemone {
namespace {

// Measured on grids of 10-node fibers (docs/robustness.md, "Costs"): peak resident memory of
// `anemone simulate` and `anemone check` per node, rounded up with a margin. The description
// holds each node's rest position and radius and a fiber's look; the world copies the
// description and packs the solver's lanes (positions, frames, forces, joint state) in the
// chosen precision.
constexpr std::uint64_t kDescriptionBytesPerNode = 64;
constexpr std::uint64_t kSolverBytesPerNode[] = {360, 260};  // double, single
constexpr std::uint64_t kBytesPerFiber = 512;
constexpr std::uint64_t kProgramBytes = 16u << 20;
// The same for `anemone render` (the skin's vertices and triangles, CPU and GPU copies) and
// `anemone export` (the glTF model: a tube mesh, joints and inverse bind matrices per fiber, then
// one rotation and translation per joint and key), per skin vertex and per joint and key.
constexpr std::uint64_t kRenderBytesPerVertex = 256;
constexpr std::uint64_t kExportBytesPerVertex = 1700;
constexpr std::uint64_t kExportBytesPerJointKey = 64;

}  // namespace

std::uint64_t estimateMemory(std::size_t fibers, std::size_t nodes, Precision precision) {
    const std::uint64_t perNode =
        kDescriptionBytesPerNode + kSolverBytesPerNode[precision == Precision::Single ? 1 : 0];
    return kProgramBytes + perNode * nodes + kBytesPerFiber * fibers;
}

SceneCost estimateCost(const WorldDesc& world) {
    SceneCost cost;
    cost.fibers = world.fibers.size();
    for (const FiberDesc& f : world.fibers) cost.nodes += f.restNodes.size();
    cost.memoryBytes = estimateMemory(cost.fibers, cost.nodes, world.settings.solver.precision);
    const SolverSettings& solver = world.settings.solver;
    cost.nodeUpdatesPerStep = double(cost.nodes) * solver.iterations *
                              (solver.mode == SolverMode::Dynamic ? solver.substeps : 1);
    for (const FiberDesc& f : world.fibers) {
        const skin::SkinCounts c =
            skin::skinCounts(f.look.skin, static_cast<int>(f.restNodes.size()), 8);
        cost.skinVertices += c.vertices;
        cost.skinTriangles += c.triangles;
    }
    cost.renderBytes = kRenderBytesPerVertex * cost.skinVertices;
    return cost;
}

std::uint64_t SceneCost::exportBytes(std::uint64_t keys) const {
    return kExportBytesPerVertex * skinVertices + kExportBytesPerJointKey * nodes * keys;
}

std::uint64_t defaultMemoryBudget() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) return 4ull << 30;
    return std::uint64_t(pages) * std::uint64_t(pageSize) / 2;
}

}  // namespace anemone
