// The world: owns the fiber descriptions (cold), the packed model and state (hot), the field, and
// runs a step as a table of contents: evaluate the field, then every block in parallel.
#include <anemone/world.hpp>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/quaternion.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "../core/parallel.hpp"
#include "../fiber/fiber_blocks.hpp"
#include "../field/culling.hpp"

namespace anemone {

using detail::kLanes;

struct World::Impl {
    WorldSettings settings;
    FlowField field;
    Obstacles obstacles;
    std::vector<FiberDesc> fibers;

    // Packing happens once, on the first step or read; readers may come from several threads
    // (the skin builder), so the first one packs under the lock and the others wait.
    std::atomic<bool> packed{false};
    std::mutex packMutex;
    detail::FiberModel model;
    detail::FiberState state;
    struct Slot {
        std::uint32_t block = 0;
        int lane = 0;
    };
    std::vector<Slot> slots;  // per fiber
    int maxLevel = 0;         // deepest anchoring level of any block

    double time = 0.0;
    std::vector<FieldSnapshot> snapshots;  // one per substep (Dynamic) or one (Paper); reused
    std::vector<detail::CullIndex> culls;  // one per snapshot, with culling on
    bool externalForces = false;           // a host force was set since the last clear
    SolverMode jointsHeldFor = SolverMode::Paper;  // which mode the joint state is current for
    std::unique_ptr<tbb::task_arena> arena;

    explicit Impl(const WorldSettings& s) : settings(s) { configureArena(); }

    void configureArena() {
        const int threads = settings.solver.threads > 0 ? settings.solver.threads
                                                        : tbb::this_task_arena::max_concurrency();
        arena = std::make_unique<tbb::task_arena>(std::max(threads, 1));
    }

    std::size_t slot(FiberId fiber, int node) const {
        const Slot& s = slots.at(fiber);
        const detail::FiberBlock& b = model.blocks[s.block];
        if (node < 0 || node >= b.nodeCount) throw std::out_of_range("node index out of range");
        return b.base + static_cast<std::size_t>(node) * kLanes + static_cast<std::size_t>(s.lane);
    }

    void pack();
    /// Dynamic mode keeps each joint as T = local / (local . rest) - rest, at rest rate.
    void jointsToSpringElongations();
    void ensurePacked() {
        if (packed.load(std::memory_order_acquire)) return;
        const std::lock_guard<std::mutex> lock(packMutex);
        if (!packed.load(std::memory_order_relaxed)) pack();
    }
};

// Groups fibers by node count (ties by id, so the layout never depends on anything but the
// fibers) and fills blocks of kLanes lanes.
void World::Impl::pack() {
    // Level: 0 for a root fixed in the world, 1 + the anchor's level otherwise (anchors are added
    // before the fibers that ride on them, so one pass in id order is enough).
    std::vector<int> level(fibers.size(), 0);
    for (std::size_t f = 0; f < fibers.size(); ++f) {
        if (fibers[f].anchorFiber >= 0)
            level[f] = level[static_cast<std::size_t>(fibers[f].anchorFiber)] + 1;
        for (FiberId g : fibers[f].guides) level[f] = std::max(level[f], level[g] + 1);
    }
    std::vector<FiberId> order(fibers.size());
    std::iota(order.begin(), order.end(), FiberId{0});
    std::stable_sort(order.begin(), order.end(), [&](FiberId a, FiberId b) {
        if (level[a] != level[b]) return level[a] < level[b];
        if (fibers[a].guides.empty() != fibers[b].guides.empty()) return fibers[a].guides.empty();
        return fibers[a].restNodes.size() < fibers[b].restNodes.size();
    });

    model = {};
    slots.assign(fibers.size(), {});
    std::size_t slotCount = 0;
    for (std::size_t k = 0; k < order.size();) {
        detail::FiberBlock block;
        block.nodeCount = static_cast<int>(fibers[order[k]].restNodes.size());
        block.level = level[order[k]];
        block.interpolated = !fibers[order[k]].guides.empty();
        block.base = slotCount;
        block.laneBase = model.blocks.size() * kLanes;
        while (k < order.size() && block.activeLanes < kLanes && level[order[k]] == block.level &&
               fibers[order[k]].guides.empty() != block.interpolated &&
               static_cast<int>(fibers[order[k]].restNodes.size()) == block.nodeCount) {
            slots[order[k]] = {static_cast<std::uint32_t>(model.blocks.size()), block.activeLanes};
            block.fibers[static_cast<std::size_t>(block.activeLanes++)] = order[k++];
        }
        slotCount += static_cast<std::size_t>(block.nodeCount) * kLanes;
        model.blocks.push_back(block);
    }
    const std::size_t laneCount = model.blocks.size() * kLanes;

    for (auto* v : {&model.restX, &model.restY, &model.restZ, &model.length, &model.radius,
                    &model.bendForce, &model.dragArea, &model.buoyantMass, &model.nodeMass}) {
        v->assign(slotCount, 0.0);
    }
    for (auto* v : {&model.anchorOffsetX, &model.anchorOffsetY, &model.anchorOffsetZ,
                    &model.breakingForceSquared}) {
        v->assign(laneCount, 0.0);
    }
    model.anchorSlot.assign(laneCount, -1);
    model.guideSlot.assign(laneCount * detail::FiberModel::kGuides, 0);
    model.guideWeight.assign(laneCount * detail::FiberModel::kGuides, 0.0);
    maxLevel = 0;
    for (const detail::FiberBlock& block : model.blocks) maxLevel = std::max(maxLevel, block.level);
    state = {};
    for (auto* v : {&state.posX, &state.posY, &state.posZ, &state.localX, &state.localY,
                    &state.localZ, &state.frameW, &state.frameX, &state.frameY, &state.frameZ,
                    &state.externalX, &state.externalY, &state.externalZ, &state.moment}) {
        v->assign(slotCount, 0.0);
    }
    for (auto* v : {&state.rootForceX, &state.rootForceY, &state.rootForceZ, &state.rootX,
                    &state.rootY, &state.rootZ, &state.rootQw, &state.rootQx, &state.rootQy,
                    &state.rootQz, &state.rootAxisX, &state.rootAxisY, &state.rootAxisZ}) {
        v->assign(laneCount, 0.0);
    }
    state.brokenAt.assign(laneCount, 0);
    state.newBreak.assign(laneCount, -1);
    state.clampHits.assign(laneCount, 0);
    state.guardHits.assign(laneCount, 0);
    jointsHeldFor = SolverMode::Paper;  // at rest: local = rest, T = 0, consistent for both

    const double density = settings.fluid.density;
    for (const detail::FiberBlock& block : model.blocks) {
        for (int lane = 0; lane < kLanes; ++lane) {
            // Padding lanes repeat lane 0's fiber; their results are never read.
            const FiberDesc& f =
                fibers[block.fibers[static_cast<std::size_t>(lane < block.activeLanes ? lane : 0)]];
            const std::size_t laneIndex = block.laneBase + static_cast<std::size_t>(lane);
            state.rootX[laneIndex] = f.restNodes[0].x;
            state.rootY[laneIndex] = f.restNodes[0].y;
            state.rootZ[laneIndex] = f.restNodes[0].z;
            state.rootQw[laneIndex] = 1.0;  // at rest every frame is the world's
            double weightSum = 0.0;
            for (double wgt : f.guideWeights) weightSum += wgt;
            for (std::size_t k = 0; k < f.guides.size() && lane < block.activeLanes; ++k) {
                const std::size_t at = laneIndex * detail::FiberModel::kGuides + k;
                model.guideSlot[at] = static_cast<std::int64_t>(slot(f.guides[k], 0));
                model.guideWeight[at] = f.guideWeights[k] / weightSum;
            }
            if (f.anchorFiber >= 0) {
                const FiberDesc& parent = fibers[static_cast<std::size_t>(f.anchorFiber)];
                const int node = f.anchorNode >= 0 ? f.anchorNode
                                                   : static_cast<int>(parent.restNodes.size()) - 1;
                const Vec3 offset =
                    f.restNodes[0] - parent.restNodes[static_cast<std::size_t>(node)];
                model.anchorSlot[laneIndex] =
                    static_cast<std::int64_t>(slot(static_cast<FiberId>(f.anchorFiber), node));
                model.anchorOffsetX[laneIndex] = offset.x;
                model.anchorOffsetY[laneIndex] = offset.y;
                model.anchorOffsetZ[laneIndex] = offset.z;
            }
            model.breakingForceSquared[laneIndex] = f.breakingForce * f.breakingForce;
            if (lane < block.activeLanes && std::isfinite(f.breakingForce))
                model.breakingEnabled = true;
            state.brokenAt[laneIndex] = block.nodeCount;
            const double fiberDensity = f.density > 0.0 ? f.density : density;
            for (int i = 0; i < block.nodeCount; ++i) {
                const std::size_t o = block.base + static_cast<std::size_t>(i) * kLanes +
                                      static_cast<std::size_t>(lane);
                const std::size_t segment = static_cast<std::size_t>(std::max(i, 1));
                const Vec3 along = f.restNodes[segment] - f.restNodes[segment - 1];
                const double length = glm::length(along);
                const Vec3 rest = along / length;
                const double radius = f.radii[static_cast<std::size_t>(i)];
                model.restX[o] = rest.x;
                model.restY[o] = rest.y;
                model.restZ[o] = rest.z;
                model.length[o] = length;
                model.radius[o] = radius;
                // eq. 11: k_i = r_i^n K, segment N_{i-1}N_i uses its upper node's radius
                // (SPEC 3.6).
                model.bendForce[o] = std::pow(radius, f.exponent) * f.stiffness * length;
                model.dragArea[o] = 0.5 * density * length * radius;  // eq. 9
                const double volume = std::numbers::pi * radius * radius * length;
                model.buoyantMass[o] = (fiberDensity - density) * volume;
                model.nodeMass[o] = (fiberDensity + density) * volume;  // with the added mass
                state.posX[o] = f.restNodes[static_cast<std::size_t>(i)].x;
                state.posY[o] = f.restNodes[static_cast<std::size_t>(i)].y;
                state.posZ[o] = f.restNodes[static_cast<std::size_t>(i)].z;
                state.localX[o] = rest.x;  // at rest every joint sits in its rest direction
                state.localY[o] = rest.y;
                state.localZ[o] = rest.z;
                state.frameW[o] = 1.0;
                if (i == 0) {
                    state.rootAxisX[laneIndex] = rest.x;
                    state.rootAxisY[laneIndex] = rest.y;
                    state.rootAxisZ[laneIndex] = rest.z;
                }
            }
        }
    }
    packed.store(true, std::memory_order_release);
}

void World::Impl::jointsToSpringElongations() {
    // The dynamic mode's joint state exists only once that mode runs: a paper-mode world never
    // pays its 48 bytes per node.
    for (auto* v :
         {&state.tanX, &state.tanY, &state.tanZ, &state.rateX, &state.rateY, &state.rateZ}) {
        v->resize(model.slotCount());
    }
    for (std::size_t o = 0; o < model.slotCount(); ++o) {
        const Vec3 t = detail::springElongation({state.localX[o], state.localY[o], state.localZ[o]},
                                                {model.restX[o], model.restY[o], model.restZ[o]});
        state.tanX[o] = t.x;
        state.tanY[o] = t.y;
        state.tanZ[o] = t.z;
        state.rateX[o] = state.rateY[o] = state.rateZ[o] = 0.0;
    }
}

World::World() : World(WorldSettings{}) {}
World::World(const WorldSettings& settings) : impl_(std::make_unique<Impl>(settings)) {}
World::World(const WorldDesc& desc) : World(desc.settings) {
    impl_->field = desc.field;
    impl_->obstacles = desc.obstacles;
    impl_->fibers.reserve(desc.fibers.size());
    for (const FiberDesc& f : desc.fibers) addFiber(f);
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

FiberId World::addFiber(const FiberDesc& fiber) {
    if (impl_->packed) {
        throw std::logic_error("anemone::World::addFiber: add every fiber before the first step");
    }
    if (std::string problem = validate(fiber); !problem.empty()) {
        throw std::invalid_argument("anemone::World::addFiber: " + problem);
    }
    if (fiber.guides.size() != fiber.guideWeights.size() ||
        fiber.guides.size() > static_cast<std::size_t>(detail::FiberModel::kGuides)) {
        throw std::invalid_argument(
            "anemone::World::addFiber: an interpolated fiber needs one weight per guide, and at "
            "most " +
            std::to_string(detail::FiberModel::kGuides) + " guides");
    }
    double weights = 0.0;
    for (std::size_t k = 0; k < fiber.guides.size(); ++k) {
        const FiberId g = fiber.guides[k];
        if (g >= impl_->fibers.size() || !impl_->fibers[g].guides.empty() ||
            impl_->fibers[g].restNodes.size() != fiber.restNodes.size() ||
            !(fiber.guideWeights[k] >= 0.0)) {
            throw std::invalid_argument(
                "anemone::World::addFiber: guide " + std::to_string(g) +
                " must be added first, simulated, with as many nodes, and a weight >= 0");
        }
        weights += fiber.guideWeights[k];
    }
    if (!fiber.guides.empty() && !(weights > 0.0)) {
        throw std::invalid_argument(
            "anemone::World::addFiber: the guide weights must not all be 0");
    }
    if (fiber.anchorFiber >= 0) {
        if (static_cast<std::size_t>(fiber.anchorFiber) >= impl_->fibers.size()) {
            throw std::invalid_argument("anemone::World::addFiber: the anchor fiber " +
                                        std::to_string(fiber.anchorFiber) + " must be added first");
        }
        const int nodes = static_cast<int>(
            impl_->fibers[static_cast<std::size_t>(fiber.anchorFiber)].restNodes.size());
        if (fiber.anchorNode >= nodes) {
            throw std::invalid_argument(
                "anemone::World::addFiber: anchor node " + std::to_string(fiber.anchorNode) +
                " is past the anchor's " + std::to_string(nodes) + " nodes");
        }
    }
    impl_->fibers.push_back(fiber);
    return static_cast<FiberId>(impl_->fibers.size() - 1);
}

FlowField& World::field() {
    return impl_->field;
}
const FlowField& World::field() const {
    return impl_->field;
}
const WorldSettings& World::settings() const {
    return impl_->settings;
}
const Obstacles& World::obstacles() const {
    return impl_->obstacles;
}

void World::setThreadCount(int threads) {
    impl_->settings.solver.threads = threads;
    impl_->configureArena();
}

void World::setSolverMode(SolverMode mode) {
    impl_->settings.solver.mode = mode;
}

int World::brokenAt(FiberId fiber) const {
    impl_->ensurePacked();
    const Impl::Slot& s = impl_->slots.at(fiber);
    return impl_->state
        .brokenAt[impl_->model.blocks[s.block].laneBase + static_cast<std::size_t>(s.lane)];
}

StepReport World::step() {
    return step(impl_->settings.solver.timeStep);
}

StepReport World::step(double dt) {
    Impl& w = *impl_;
    w.ensurePacked();
    if (!(dt > 0.0) || !std::isfinite(dt)) {
        throw std::invalid_argument("anemone::World::step: dt must be finite and > 0");
    }
    const SolverSettings& solver = w.settings.solver;
    detail::SolverConstants constants;
    constants.mode = solver.mode;
    constants.drag = w.settings.fluid.drag;
    constants.density = w.settings.fluid.density;
    constants.externalForces = w.externalForces;
    constants.viscosity = w.settings.fluid.viscosity;
    constants.gravity = w.settings.fluid.gravity;
    constants.structuralDamping = std::max(solver.structuralDamping, 0.0);
    constants.obstacles = &w.obstacles;
    if (solver.mode == SolverMode::Dynamic && w.jointsHeldFor != SolverMode::Dynamic) {
        w.jointsToSpringElongations();
    }
    w.jointsHeldFor = solver.mode;

    // 1. Every track and carrier at the new time (Dynamic: at the end of every substep).
    const double start = w.time;
    w.time += dt;
    int passes = 1;
    double passDuration = dt;
    if (solver.mode == SolverMode::Paper) {
        // The relaxation is a fraction per 50 ms; a shorter step takes the fraction that gives
        // the same response per second, a longer one never more than the fraction itself.
        const double perReference = std::clamp(solver.relaxation, 0.0, 1.0);
        const double adapted = 1.0 - std::pow(1.0 - perReference, dt / 0.05);
        constants.relaxation = std::min(perReference, adapted);
        constants.maxTurnChord =
            2.0 * std::sin(0.5 * std::clamp(solver.maxJointTurn, 0.0, std::numbers::pi));
        passes = std::max(solver.iterations, 1);
        passDuration = dt / passes;
        w.snapshots.resize(1);
        w.field.snapshot(w.time, w.snapshots[0]);
    } else {
        passes = std::max(solver.substeps, 1);
        passDuration = dt / passes;
        w.snapshots.resize(static_cast<std::size_t>(passes));
        for (int k = 0; k < passes; ++k) {
            const double t = k + 1 == passes ? w.time : start + passDuration * (k + 1);
            w.field.snapshot(t, w.snapshots[static_cast<std::size_t>(k)]);
        }
    }
    const bool culling = solver.cullSpeed > 0.0;
    w.culls.resize(culling ? w.snapshots.size() : 0);
    for (std::size_t k = 0; k < w.culls.size(); ++k) {
        w.culls[k].build(w.snapshots[k], solver.cullSpeed);
    }
    std::fill(w.state.newBreak.begin(), w.state.newBreak.end(), -1);
    std::fill(w.state.clampHits.begin(), w.state.clampHits.end(), 0u);
    std::fill(w.state.guardHits.begin(), w.state.guardHits.end(), 0u);
    // 2. Every block of fibers, in parallel; anchored fibers after the fibers they ride on.
    // Blocks are sorted by level, so each level is a contiguous range.
    for (int pass = 0; pass < passes; ++pass) {
        const std::size_t k = std::min<std::size_t>(pass, w.snapshots.size() - 1);
        const FieldSnapshot& snapshot = w.snapshots[k];
        constants.cull = culling ? &w.culls[k] : nullptr;
        std::size_t first = 0;
        for (int level = 0; level <= w.maxLevel; ++level) {
            std::size_t last = first;
            while (last < w.model.blocks.size() && w.model.blocks[last].level == level) ++last;
            detail::parallelFor(*w.arena, last - first, [&](std::size_t b) {
                const detail::FiberBlock& block = w.model.blocks[first + b];
                if (block.interpolated) {
                    detail::interpolateBlock(block, w.model, w.state);
                } else {
                    detail::stepBlock(block, w.model, w.state, snapshot, passDuration, constants);
                }
            });
            first = last;
        }
    }
    // 3. The report: counters and breaks of every lane in use.
    StepReport report;
    report.time = w.time;
    report.nodeSteps = totalNodeCount();
    for (const detail::FiberBlock& block : w.model.blocks) {
        for (int l = 0; l < block.activeLanes; ++l) {
            const std::size_t lane = block.laneBase + static_cast<std::size_t>(l);
            report.clampCount += w.state.clampHits[lane];
            report.nanGuardCount += w.state.guardHits[lane];
            if (w.state.newBreak[lane] >= 0) {
                report.breaks.push_back(
                    {block.fibers[static_cast<std::size_t>(l)], w.state.newBreak[lane], w.time});
            }
        }
    }
    if (report.clampCount) report.flags |= StepReport::kClampFired;
    if (report.nanGuardCount) report.flags |= StepReport::kNanGuarded;
    if (!report.breaks.empty()) {
        report.flags |= StepReport::kFiberBroke;
        std::sort(report.breaks.begin(), report.breaks.end(),
                  [](const FiberBreak& a, const FiberBreak& b) { return a.fiber < b.fiber; });
    }
    return report;
}

double World::time() const {
    return impl_->time;
}

void World::setExternalForce(FiberId fiber, int node, Vec3 force) {
    impl_->ensurePacked();
    const std::size_t o = impl_->slot(fiber, node);
    impl_->state.externalX[o] = force.x;
    impl_->state.externalY[o] = force.y;
    impl_->state.externalZ[o] = force.z;
    impl_->externalForces = true;
}

void World::clearExternalForces() {
    impl_->ensurePacked();
    impl_->externalForces = false;
    for (auto* v : {&impl_->state.externalX, &impl_->state.externalY, &impl_->state.externalZ}) {
        std::fill(v->begin(), v->end(), 0.0);
    }
}

std::size_t World::fiberCount() const {
    return impl_->fibers.size();
}

int World::nodeCount(FiberId fiber) const {
    return static_cast<int>(impl_->fibers.at(fiber).restNodes.size());
}

std::size_t World::totalNodeCount() const {
    std::size_t total = 0;
    for (const FiberDesc& f : impl_->fibers) total += f.restNodes.size();
    return total;
}

Vec3 World::nodePosition(FiberId fiber, int node) const {
    impl_->ensurePacked();
    const std::size_t o = impl_->slot(fiber, node);
    return {impl_->state.posX[o], impl_->state.posY[o], impl_->state.posZ[o]};
}

void World::copyNodePositions(FiberId fiber, std::span<Vec3> out) const {
    const int n = nodeCount(fiber);
    if (out.size() < static_cast<std::size_t>(n)) {
        throw std::invalid_argument("anemone::World::copyNodePositions: output span too small");
    }
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = nodePosition(fiber, i);
}

NodeFrame World::nodeFrame(FiberId fiber, int node) const {
    impl_->ensurePacked();
    const FiberDesc& f = impl_->fibers.at(fiber);
    // The rest frame at `node`, parallel-transported along the rest skeleton from the root, is
    // turned by the node's frame quaternion G_i.
    auto restDirection = [&](std::size_t i) {
        const std::size_t s = std::max<std::size_t>(i, 1);
        return glm::normalize(f.restNodes[s] - f.restNodes[s - 1]);
    };
    Vec3 tangent = restDirection(0);
    Vec3 normal = glm::cross(tangent, std::abs(tangent.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
    normal = glm::normalize(glm::cross(normal, tangent));
    for (int i = 1; i <= node; ++i) {
        const Vec3 next = restDirection(static_cast<std::size_t>(i));
        const glm::dquat turn = glm::rotation(tangent, next);
        normal = glm::normalize(turn * normal);
        tangent = next;
    }
    const std::size_t o = impl_->slot(fiber, node);
    const glm::dquat g(impl_->state.frameW[o], impl_->state.frameX[o], impl_->state.frameY[o],
                       impl_->state.frameZ[o]);
    NodeFrame frame;
    frame.tangent = glm::normalize(g * tangent);
    frame.normal = glm::normalize(g * normal);
    frame.binormal = glm::cross(frame.tangent, frame.normal);
    return frame;
}

Vec3 World::rootForce(FiberId fiber) const {
    impl_->ensurePacked();
    const Impl::Slot& s = impl_->slots.at(fiber);
    const std::size_t lane =
        impl_->model.blocks[s.block].laneBase + static_cast<std::size_t>(s.lane);
    return {impl_->state.rootForceX[lane], impl_->state.rootForceY[lane],
            impl_->state.rootForceZ[lane]};
}

double World::transmittedMoment(FiberId fiber, int node) const {
    impl_->ensurePacked();
    return impl_->state.moment[impl_->slot(fiber, node)];
}

double World::maxSegmentLengthError() const {
    impl_->ensurePacked();
    const Impl& w = *impl_;
    double worst = 0.0;
    for (const detail::FiberBlock& b : w.model.blocks) {
        for (int l = 0; l < b.activeLanes; ++l) {
            const int broken = w.state.brokenAt[b.laneBase + static_cast<std::size_t>(l)];
            // Segments still attached to the root; a broken-off piece drifts rigidly in world
            // coordinates, where its lengths are only as exact as its distance allows.
            for (int i = 1; i < std::min(b.nodeCount, broken); ++i) {
                const std::size_t o =
                    b.base + static_cast<std::size_t>(i) * kLanes + static_cast<std::size_t>(l);
                const std::size_t p = o - kLanes;
                const double dx = w.state.posX[o] - w.state.posX[p];
                const double dy = w.state.posY[o] - w.state.posY[p];
                const double dz = w.state.posZ[o] - w.state.posZ[p];
                const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
                worst = std::max(worst, std::abs(length - w.model.length[o]) / w.model.length[o]);
            }
        }
    }
    return worst;
}

const FiberDesc& World::fiberDesc(FiberId fiber) const {
    return impl_->fibers.at(fiber);
}

}  // namespace anemone
