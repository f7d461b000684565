// The cost model: what a scene needs, from its description, before anything is built.
#include <anemone/scene.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "../field/canopy.hpp"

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
    const bool dynamic = solver.mode == SolverMode::Dynamic;
    double perNode = 1.0;
    switch (solver.bending) {
        case BendingLaw::Paper:
            break;
        case BendingLaw::Beam:
            perNode = dynamic ? kBeamDynamicCost : kBeamQuasiStaticCost;
            break;
    }
    cost.fieldEvaluation = kFieldCostPerSingularity *
                           double(std::max<std::size_t>(1, world.field.singularities.size()));
    if (seabedShapesTheFlow(world)) {
        double terms = 0.0;  // the floor's images and the rocks' doublets
        if (world.settings.seabed.flow == SeabedFlow::Solid) {
            for (const Singularity& s : world.field.singularities)
                terms += s.kind == SingularityKind::Directional || !world.obstacles.terrain ? 0 : 1;
            terms += double(world.obstacles.rocks.size());
        }
        cost.fieldEvaluation += kSeabedPassCost + kFieldCostPerSingularity * terms;
    }
    double canopyPerNode = 0.0;
    if (hasCanopy(world.settings, world.obstacles) && !world.fibers.empty()) {
        canopyPerNode = kCanopyPassCost;
        cost.memoryBytes += static_cast<std::uint64_t>(std::min(
            1e18, double(kCanopyBytesPerColumn) *
                      detail::canopyColumnCount(*world.obstacles.terrain, world.settings.canopy)));
    }
    cost.nodeUpdatesPerStep = double(cost.nodes) * solver.iterations *
                                  (dynamic ? solver.substeps : 1) *
                                  (perNode + cost.fieldEvaluation) +
                              double(cost.nodes) * canopyPerNode;
    for (const FiberDesc& f : world.fibers) {
        const skin::SkinCounts c =
            skin::skinCounts(f.look.skin, static_cast<int>(f.restNodes.size()), 8);
        cost.skinVertices += c.vertices;
        cost.skinTriangles += c.triangles;
    }
    // The scenery's meshes: the terrain's grid, one icosphere a rock, one fish a carrier. Each
    // kind's count is what its mesh function makes, measured once on a default one.
    static const std::uint64_t rockVertices = scenery::rockMesh(Rock{}).positions.size();
    static const std::uint64_t fishVertices = scenery::fishMesh(Carrier::Look{}).positions.size();
    if (const auto& terrain = world.obstacles.terrain) {
        const std::uint64_t samples =
            std::uint64_t(terrain->countX) * std::uint64_t(terrain->countY);
        cost.sceneryVertices += samples;
        cost.memoryBytes += sizeof(double) * samples;  // the heights every run keeps
    }
    cost.sceneryVertices +=
        rockVertices * world.obstacles.rocks.size() + fishVertices * world.field.carriers.size();
    cost.renderBytes = kRenderBytesPerVertex * (cost.skinVertices + cost.sceneryVertices);
    return cost;
}

std::uint64_t SceneCost::exportBytes(std::uint64_t keys) const {
    return kExportBytesPerVertex * (skinVertices + sceneryVertices) +
           kExportBytesPerJointKey * nodes * keys;
}

namespace {

/// What is left under the address-space and data limits (ulimit -v, -d), less a quarter for
/// what the estimate does not count (code, stacks, the allocator's slack); ~0 with no limit.
std::uint64_t roomUnderResourceLimits() {
    std::uint64_t room = ~std::uint64_t(0);
#if !defined(__EMSCRIPTEN__)
    // The process's mapped size now, from /proc/self/statm (pages).
    std::uint64_t mappedPages = 0;
    if (std::FILE* statm = std::fopen("/proc/self/statm", "r")) {
        unsigned long long pages = 0;
        if (std::fscanf(statm, "%llu", &pages) == 1) mappedPages = pages;
        std::fclose(statm);
    }
    const std::uint64_t mapped = mappedPages * std::uint64_t(::sysconf(_SC_PAGESIZE));
    for (const int resource : {RLIMIT_AS, RLIMIT_DATA}) {
        struct rlimit limit {};
        if (::getrlimit(resource, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) continue;
        const std::uint64_t cap = limit.rlim_cur;
        room = std::min(room, cap > mapped ? (cap - mapped) / 4 * 3 : 0);
    }
#endif
    return room;
}

/// The memory.max of this process's cgroup (v2), or of the v1 memory controller; ~0 if none.
std::uint64_t cgroupMemoryLimit() {
    std::uint64_t limit = ~std::uint64_t(0);
#if !defined(__EMSCRIPTEN__)
    const auto readNumber = [](const std::string& path, std::uint64_t& value) {
        std::FILE* file = std::fopen(path.c_str(), "r");
        if (!file) return false;
        unsigned long long v = 0;
        const bool ok = std::fscanf(file, "%llu", &v) == 1;  // "max" reads as no number
        std::fclose(file);
        if (ok) value = v;
        return ok;
    };
    std::string cgroup;  // "0::/some/path" for v2
    if (std::FILE* file = std::fopen("/proc/self/cgroup", "r")) {
        char line[4096];
        while (std::fgets(line, sizeof line, file)) {
            const std::string text(line);
            if (text.rfind("0::", 0) == 0) cgroup = text.substr(3, text.find_last_not_of("\n") - 2);
        }
        std::fclose(file);
    }
    std::uint64_t value = 0;
    if (!cgroup.empty() && readNumber("/sys/fs/cgroup" + cgroup + "/memory.max", value))
        limit = std::min(limit, value);
    if (readNumber("/sys/fs/cgroup/memory.max", value)) limit = std::min(limit, value);
    if (readNumber("/sys/fs/cgroup/memory/memory.limit_in_bytes", value))
        limit = std::min(limit, value);
#endif
    return limit;
}

}  // namespace

std::uint64_t defaultMemoryBudget() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    const std::uint64_t physical =
        pages > 0 && pageSize > 0 ? std::uint64_t(pages) * std::uint64_t(pageSize) : 8ull << 30;
    const std::uint64_t cgroup = cgroupMemoryLimit();
    return std::min({physical / 2, roomUnderResourceLimits(),
                     cgroup == ~std::uint64_t(0) ? cgroup : cgroup / 4 * 3});
}

}  // namespace anemone
