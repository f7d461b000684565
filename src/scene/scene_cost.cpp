// The cost model: what a scene needs, from its description, before anything is built.
#include <anemone/scene.hpp>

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
    return cost;
}

std::uint64_t defaultMemoryBudget() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) return 4ull << 30;
    return std::uint64_t(pages) * std::uint64_t(pageSize) / 2;
}

}  // namespace anemone
