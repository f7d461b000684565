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
#include <cstdio>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "../core/instruction_set.hpp"
#include "../core/parallel.hpp"
#include "../fiber/fiber_blocks.hpp"
#include "../field/canopy.hpp"
#include "../field/culling.hpp"

namespace anemone {

struct World::Impl {
    WorldSettings settings;
    FlowField field;
    Obstacles obstacles;
    std::vector<FiberDesc> fibers;

    // Packing happens once, on the first step or read; readers may come from several threads
    // (the skin builder), so the first one packs under the lock and the others wait. One of the
    // two packings is used, chosen by the solver's precision (decision 0007).
    std::atomic<bool> packed{false};
    std::mutex packMutex;
    detail::Packing<double> exact;
    detail::Packing<float> fast;

    double time = 0.0;
    std::vector<FieldSnapshot> snapshots;  // one per substep (Dynamic) or one (Paper); reused
    std::vector<detail::CullIndex> culls;  // one per snapshot, with culling on
    bool externalForces = false;           // a host force was set since the last clear
    std::size_t nodeTotal = 0;             // nodes of every fiber
    SolverMode jointsHeldFor = SolverMode::Paper;  // which mode the joint state is current for
    std::unique_ptr<detail::WorkerThreads> workers;
    detail::CanopyColumns canopyColumns;  // scratch of updateCanopy

    explicit Impl(const WorldSettings& s) : settings(s) { startWorkers(); }
    // A copy steps as the original would; only the scratch and the thread pool are its own.
    Impl(const Impl& other)
        : settings(other.settings),
          field(other.field),
          obstacles(other.obstacles),
          fibers(other.fibers),
          packed(other.packed.load(std::memory_order_acquire)),
          exact(other.exact),
          fast(other.fast),
          time(other.time),
          externalForces(other.externalForces),
          nodeTotal(other.nodeTotal),
          jointsHeldFor(other.jointsHeldFor) {
        startWorkers();
    }

    void startWorkers() {
        workers = std::make_unique<detail::WorkerThreads>(settings.solver.threads);
    }

    /// Calls f with the packing in use.
    template <class F>
    decltype(auto) visit(F&& f) {
        ensurePacked();
        return settings.solver.precision == Precision::Single ? f(fast) : f(exact);
    }

    void ensurePacked() {
        if (packed.load(std::memory_order_acquire)) return;
        const std::lock_guard<std::mutex> lock(packMutex);
        if (packed.load(std::memory_order_relaxed)) return;
        if (settings.solver.precision == Precision::Single) {
            detail::pack(std::span<const FiberDesc>(fibers), settings.fluid.density,
                         settings.solver.bending, fast);
        } else {
            detail::pack(std::span<const FiberDesc>(fibers), settings.fluid.density,
                         settings.solver.bending, exact);
        }
        jointsHeldFor = SolverMode::Paper;  // at rest: local = rest, T = 0, consistent for both
        packed.store(true, std::memory_order_release);
    }

    template <class Real>
    StepReport step(detail::Packing<Real>& packing, double dt);
    template <class Real>
    void updateCanopy(const detail::Packing<Real>& packing);
};

namespace {

/// The canopy of the fibers' rest shapes; null where there is none.
std::shared_ptr<const Canopy> restCanopy(const WorldDesc& desc) {
    if (!hasCanopy(desc.settings, desc.obstacles) || desc.fibers.empty()) return nullptr;
    const Terrain& terrain = *desc.obstacles.terrain;
    detail::CanopyColumns columns;
    columns.reset(terrain, desc.settings.canopy);
    for (const FiberDesc& f : desc.fibers) {
        const std::vector<Vec3>& at = f.restNodes;
        if (at.empty() || f.radii.size() != at.size()) continue;  // refused by addFiber
        const double floor = terrain.heightAt(at[0].x, at[0].y);
        for (std::size_t i = 1; i < at.size(); ++i) {
            const Vec3 middle = 0.5 * (at[i - 1] + at[i]);
            columns.add(middle.x, middle.y, middle.z - floor, std::abs(at[i].z - at[i - 1].z),
                        f.radii[i - 1] + f.radii[i]);
        }
    }
    auto canopy = std::make_shared<Canopy>();
    columns.finish(*canopy);
    return canopy;
}

}  // namespace

bool hasCanopy(const WorldSettings& settings, const Obstacles& obstacles) {
    return obstacles.terrain && settings.canopy.shelter == CanopyShelter::Exponential;
}

Seabed seabedOf(const WorldDesc& desc) {
    Seabed seabed;
    if (!desc.obstacles.empty())
        seabed.obstacles = std::make_shared<const Obstacles>(desc.obstacles);
    seabed.settings = desc.settings.seabed;
    seabed.canopy = restCanopy(desc);
    return seabed;
}

bool seabedShapesTheFlow(const WorldDesc& desc) {
    const bool canopy = hasCanopy(desc.settings, desc.obstacles) && !desc.fibers.empty();
    return Seabed::shapesTheFlow(desc.obstacles, desc.settings.seabed, canopy);
}

World::World() : World(WorldSettings{}) {}
std::string settingsConflict(const WorldSettings& settings) {
    const auto text = [](double v) {  // six significant digits, as a message wants them
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%g", v);
        return std::string(buffer);
    };
    const SeabedSettings& seabed = settings.seabed;
    if (!(seabed.roughness < seabed.layerHeight)) {
        return "roughness: the roughness z0 = " + text(seabed.roughness) +
               " m is not below the boundary layer's height (layer_height = " +
               text(seabed.layerHeight) + " m); make it smaller, or layer_height larger";
    }
    return {};
}

World::World(const WorldSettings& settings) {
    if (const std::string conflict = settingsConflict(settings); !conflict.empty())
        throw std::invalid_argument(conflict);
    impl_ = std::make_unique<Impl>(settings);
}
World::World(const WorldDesc& desc) : World(desc.settings) {
    if (hasCanopy(desc.settings, desc.obstacles) &&
        detail::canopyColumnCount(*desc.obstacles.terrain, desc.settings.canopy) >
            double(kMaxCanopyColumns)) {
        throw std::invalid_argument(
            "anemone::World: the canopy's column_size makes more than " +
            std::to_string(kMaxCanopyColumns) +
            " columns over the terrain; make it larger, or the canopy's shelter none");
    }
    impl_->field = desc.field;
    impl_->field.seabed = seabedOf(desc);
    impl_->obstacles = desc.obstacles;
    impl_->fibers.reserve(desc.fibers.size());
    for (const FiberDesc& f : desc.fibers) addFiber(f);
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::World(const World& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
World& World::operator=(const World& other) {
    if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
    return *this;
}

// ---- saved state ------------------------------------------------------------------------------

// The state of the packing in use, and what identifies the world it belongs to.
struct WorldState::Data {
    double time = 0.0;
    Precision precision = Precision::Double;
    SolverMode jointsHeldFor = SolverMode::Paper;
    std::size_t fiberCount = 0, nodeTotal = 0;
    std::uint64_t layout = 0;  // layoutOf the packing it came from
    detail::FiberStateT<double> exact;
    detail::FiberStateT<float> fast;
};

WorldState::WorldState() = default;
WorldState::~WorldState() = default;
WorldState::WorldState(const WorldState& other)
    : data_(other.data_ ? std::make_unique<Data>(*other.data_) : nullptr) {}
WorldState& WorldState::operator=(const WorldState& other) {
    if (this != &other) data_ = other.data_ ? std::make_unique<Data>(*other.data_) : nullptr;
    return *this;
}
WorldState::WorldState(WorldState&&) noexcept = default;
WorldState& WorldState::operator=(WorldState&&) noexcept = default;

double WorldState::time() const {
    return data_ ? data_->time : 0.0;
}
bool WorldState::empty() const {
    return data_ == nullptr;
}

namespace {
template <class Real>
std::size_t stateBytes(const detail::FiberStateT<Real>& state) {
    std::size_t bytes = 0;
    detail::forEachStateArray(
        state, [&](const auto& array) { bytes += array.capacity() * sizeof(array[0]); });
    return bytes;
}

// A fingerprint of where every fiber sits in a packing: two worlds with the same fibers (other
// stiffnesses, say) have the same one, and a state moves between them.
template <class Real>
std::uint64_t layoutOf(const detail::Packing<Real>& packing) {
    std::uint64_t hash = 1469598103934665603ull;  // FNV-1a
    auto mix = [&](std::uint64_t v) {
        hash ^= v;
        hash *= 1099511628211ull;
    };
    for (const auto& block : packing.model.blocks) {
        mix(block.base);
        mix(static_cast<std::uint64_t>(block.nodeCount));
        mix(static_cast<std::uint64_t>(block.activeLanes));
        for (int l = 0; l < block.activeLanes; ++l) mix(block.fibers[static_cast<std::size_t>(l)]);
    }
    return hash;
}
}  // namespace

std::size_t WorldState::bytes() const {
    return data_ ? sizeof(Data) + stateBytes(data_->exact) + stateBytes(data_->fast) : 0;
}

WorldState World::saveState() const {
    WorldState saved;
    saved.data_ = std::make_unique<WorldState::Data>();
    WorldState::Data& data = *saved.data_;
    data.time = impl_->time;
    data.precision = impl_->settings.solver.precision;
    data.fiberCount = impl_->fibers.size();
    data.nodeTotal = impl_->nodeTotal;
    impl_->visit([&](const auto& packing) {
        data.layout = layoutOf(packing);
        if constexpr (std::is_same_v<std::decay_t<decltype(packing)>, detail::Packing<double>>) {
            data.exact = packing.state;
        } else {
            data.fast = packing.state;
        }
    });
    data.jointsHeldFor = impl_->jointsHeldFor;  // after visit: packing resets it
    return saved;
}

void World::restoreState(const WorldState& state) {
    if (state.data_ == nullptr) {
        throw std::invalid_argument("anemone::World::restoreState: the state is empty");
    }
    const WorldState::Data& data = *state.data_;
    if (data.fiberCount != impl_->fibers.size() || data.nodeTotal != impl_->nodeTotal ||
        data.precision != impl_->settings.solver.precision) {
        throw std::invalid_argument(
            "anemone::World::restoreState: the state was saved from another world (other fibers "
            "or another precision)");
    }
    impl_->visit([&](auto& packing) {
        if (layoutOf(packing) != data.layout) {
            throw std::invalid_argument(
                "anemone::World::restoreState: the state was saved from a world whose fibers "
                "differ from this one's");
        }
        if constexpr (std::is_same_v<std::decay_t<decltype(packing)>, detail::Packing<double>>) {
            packing.state = data.exact;
        } else {
            packing.state = data.fast;
        }
    });
    impl_->time = data.time;
    impl_->jointsHeldFor = data.jointsHeldFor;
}

InstructionSet bestInstructionSet() {
    return detail::bestSupportedInstructionSet();
}
InstructionSet compiledInstructionSet() {
    return detail::kCompiledFor;
}

InstructionSet World::instructionSet() const {
    return detail::resolveInstructionSet(impl_->settings.solver.instructionSet);
}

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
    impl_->nodeTotal += fiber.restNodes.size();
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
    impl_->startWorkers();
}

void World::setSolverMode(SolverMode mode) {
    impl_->settings.solver.mode = mode;
}

int World::brokenAt(FiberId fiber) const {
    return impl_->visit([&](const auto& p) { return p.state.brokenAt[p.lane(fiber)]; });
}

StepReport World::step() {
    return step(impl_->settings.solver.timeStep);
}

StepReport World::step(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt)) {
        throw std::invalid_argument("anemone::World::step: dt must be finite and > 0");
    }
    return impl_->visit([&](auto& packing) { return impl_->step(packing, dt); });
}

template <class Real>
StepReport World::Impl::step(detail::Packing<Real>& packing, double dt) {
    Impl& w = *this;
    detail::FiberModelT<Real>& model = packing.model;
    detail::FiberStateT<Real>& state = packing.state;
    const SolverSettings& solver = w.settings.solver;
    const FluidSettings& fluid = w.settings.fluid;
    detail::SolverConstants constants;
    constants.fluid = &fluid;
    constants.solver = &solver;
    constants.instructionSet = detail::resolveInstructionSet(solver.instructionSet);
    constants.reynoldsPerSpeedRadius = fluid.density * 2.0 / fluid.viscosity;
    constants.externalForces = w.externalForces;
    constants.bending = solver.bending;
    constants.normalDrag = fluid.dragDirectionFor(solver.bending) == DragDirection::Normal;
    {
        // Skin friction's coefficient on A |V_t| V_t (quadratic) or A V_t (linear), A the drag
        // area 1/2 rho L r: 1/2 rho C_f pi 2r L = 2 pi C_f A, and the linear law's share
        // pi C_f / 1.2 of its normal coefficient (docs/validation.md#drag-direction).
        const double friction = FluidSettings::kSkinFrictionRange.clamp(fluid.skinFriction);
        constexpr double kPi = std::numbers::pi;
        constants.skinFriction = fluid.drag == DragModel::Quadratic
                                     ? 2.0 * kPi * friction
                                     : kPi * friction / detail::kCylinderDragCoefficient;
    }
    constants.obstacles = &w.obstacles;
    if (solver.mode == SolverMode::Dynamic && w.jointsHeldFor != SolverMode::Dynamic) {
        detail::jointsToSpringElongations(packing);
    }
    w.jointsHeldFor = solver.mode;
    // 1. The canopy of the fibers as they stand now, then every track and carrier at the new
    // time (Dynamic: at the end of every substep).
    w.updateCanopy(packing);
    const double start = w.time;
    w.time += dt;
    int passes = 1;
    double passDuration = dt;
    if (solver.mode == SolverMode::Paper) {
        // The relaxation is a fraction per reference step; a shorter step takes the fraction
        // that gives the same response per second, a longer one never more than the fraction
        // itself.
        const double perReference = SolverSettings::kRelaxationRange.clamp(solver.relaxation);
        const double adapted = 1.0 - std::pow(1.0 - perReference, dt / kReferenceTimeStep);
        constants.relaxation = std::min(perReference, adapted);
        constants.maxTurnChord =
            2.0 * std::sin(0.5 * SolverSettings::kMaxJointTurnRange.clamp(solver.maxJointTurn));
        passes = SolverSettings::kIterationsRange.clamp(solver.iterations);
        passDuration = dt / passes;
        w.snapshots.resize(1);
        w.field.snapshot(w.time, w.snapshots[0]);
    } else {
        passes = SolverSettings::kSubstepsRange.clamp(solver.substeps);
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
        w.culls[k].build(w.snapshots[k].data(), solver.cullSpeed);
    }
    std::fill(state.newBreak.begin(), state.newBreak.end(), -1);
    std::fill(state.clampHits.begin(), state.clampHits.end(), 0u);
    std::fill(state.guardHits.begin(), state.guardHits.end(), 0u);
    std::fill(state.flipHits.begin(), state.flipHits.end(), 0u);
    // 2. Every block of fibers, in parallel; anchored fibers after the fibers they ride on.
    // Blocks are sorted by level, so each level is a contiguous range.
    for (int pass = 0; pass < passes; ++pass) {
        const std::size_t k = std::min<std::size_t>(pass, w.snapshots.size() - 1);
        const FieldSnapshot& snapshot = w.snapshots[k];
        constants.cull = culling ? &w.culls[k] : nullptr;
        std::size_t first = 0;
        for (int level = 0; level <= packing.maxLevel; ++level) {
            std::size_t last = first;
            while (last < model.blocks.size() && model.blocks[last].level == level) ++last;
            w.workers->parallelFor(last - first, [&](std::size_t b) {
                const auto& block = model.blocks[first + b];
                if (block.interpolated) {
                    detail::interpolateBlock(block, model, state);
                } else {
                    detail::stepBlock(block, model, state, snapshot.data(), passDuration,
                                      constants);
                }
            });
            first = last;
        }
    }
    // 3. The report: counters and breaks of every lane in use.
    StepReport report;
    report.time = w.time;
    report.nodeSteps = w.nodeTotal;
    for (const auto& block : model.blocks) {
        for (int l = 0; l < block.activeLanes; ++l) {
            const std::size_t lane = block.laneBase + static_cast<std::size_t>(l);
            report.clampCount += state.clampHits[lane];
            report.nanGuardCount += state.guardHits[lane];
            report.unsettledCount += state.flipHits[lane] > 0 ? 1u : 0u;
            if (state.newBreak[lane] >= 0) {
                report.breaks.push_back(
                    {block.fibers[static_cast<std::size_t>(l)], state.newBreak[lane], w.time});
            }
        }
    }
    if (report.clampCount) report.flags |= StepReport::kClampFired;
    if (report.nanGuardCount) report.flags |= StepReport::kNanGuarded;
    if (report.unsettledCount) report.flags |= StepReport::kUnsettled;
    if (!report.breaks.empty()) {
        report.flags |= StepReport::kFiberBroke;
        std::sort(report.breaks.begin(), report.breaks.end(),
                  [](const FiberBreak& a, const FiberBreak& b) { return a.fiber < b.fiber; });
    }
    return report;
}

template <class Real>
void World::Impl::updateCanopy(const detail::Packing<Real>& packing) {
    if (!hasCanopy(settings, obstacles) || fibers.empty()) return;
    const Terrain& terrain = *obstacles.terrain;
    const detail::FiberModelT<Real>& model = packing.model;
    const detail::FiberStateT<Real>& state = packing.state;
    constexpr int kLanes = detail::FiberModelT<Real>::kLanes;
    canopyColumns.reset(terrain, settings.canopy);
    for (const auto& b : model.blocks) {
        // Node by node across the block's lanes, in the arrays' order; a broken-off piece drifts
        // away and is not counted.
        double rootX[kLanes], rootY[kLanes], rootAboveFloor[kLanes];
        int attached[kLanes];
        for (int l = 0; l < b.activeLanes; ++l) {
            const std::size_t lane = b.laneBase + static_cast<std::size_t>(l);
            rootX[l] = state.rootX[lane];
            rootY[l] = state.rootY[lane];
            rootAboveFloor[l] = state.rootZ[lane] - terrain.heightAt(rootX[l], rootY[l]);
            attached[l] = std::min(b.nodeCount, state.brokenAt[lane]);
        }
        for (int i = 1; i < b.nodeCount; ++i) {
            const std::size_t o = b.base + static_cast<std::size_t>(i) * kLanes;
            const std::size_t m = b.modelBase + static_cast<std::size_t>(i) * kLanes;
            for (int l = 0; l < b.activeLanes; ++l) {
                if (i >= attached[l]) continue;
                const std::size_t at = o + static_cast<std::size_t>(l), below = at - kLanes;
                const double z = double(state.posZ[at]), zBelow = double(state.posZ[below]);
                canopyColumns.add(rootX[l] + 0.5 * double(state.posX[at] + state.posX[below]),
                                  rootY[l] + 0.5 * double(state.posY[at] + state.posY[below]),
                                  rootAboveFloor[l] + 0.5 * (z + zBelow), std::abs(z - zBelow),
                                  double(model.radius[m + static_cast<std::size_t>(l)] +
                                         model.radius[m + static_cast<std::size_t>(l) - kLanes]));
            }
        }
    }
    // A new canopy every step: a copy of the field (a host's, another World's) keeps its own.
    auto canopy = std::make_shared<Canopy>();
    canopyColumns.finish(*canopy);
    field.seabed.canopy = std::move(canopy);
}

double World::time() const {
    return impl_->time;
}

void World::setExternalForce(FiberId fiber, int node, Vec3 force) {
    impl_->visit([&](auto& p) {
        using Real = typename std::decay_t<decltype(p.state.posX)>::value_type;
        const std::size_t o = p.slot(fiber, node);
        p.state.externalX[o] = static_cast<Real>(force.x);
        p.state.externalY[o] = static_cast<Real>(force.y);
        p.state.externalZ[o] = static_cast<Real>(force.z);
    });
    impl_->externalForces = true;
}

void World::clearExternalForces() {
    impl_->externalForces = false;
    impl_->visit([](auto& p) {
        for (auto* v : {&p.state.externalX, &p.state.externalY, &p.state.externalZ}) {
            std::fill(v->begin(), v->end(), 0);
        }
    });
}

std::size_t World::fiberCount() const {
    return impl_->fibers.size();
}

int World::nodeCount(FiberId fiber) const {
    return static_cast<int>(impl_->fibers.at(fiber).restNodes.size());
}

std::size_t World::totalNodeCount() const {
    return impl_->nodeTotal;
}

Vec3 World::nodePosition(FiberId fiber, int node) const {
    return impl_->visit(
        [&](const auto& p) { return p.position(p.slot(fiber, node), p.lane(fiber)); });
}

void World::copyNodePositions(FiberId fiber, std::span<Vec3> out) const {
    const int n = nodeCount(fiber);
    if (out.size() < static_cast<std::size_t>(n)) {
        throw std::invalid_argument("anemone::World::copyNodePositions: output span too small");
    }
    impl_->visit([&](const auto& p) {
        const std::size_t lane = p.lane(fiber);
        for (int i = 0; i < n; ++i)
            out[static_cast<std::size_t>(i)] = p.position(p.slot(fiber, i), lane);
    });
}

void World::copyAllNodePositions(std::span<Vec3> out) const {
    if (out.size() < impl_->nodeTotal) {
        throw std::invalid_argument("anemone::World::copyAllNodePositions: output span too small");
    }
    // Every fiber's rows start at the sum of the node counts before it; chunks of fibers are
    // gathered out of the lanes in parallel (a host that reads every node every frame pays for
    // this copy as much as for a good part of the step).
    const std::size_t fiberCount = impl_->fibers.size();
    std::vector<std::size_t> firstRow(fiberCount + 1, 0);
    for (FiberId f = 0; f < fiberCount; ++f)
        firstRow[f + 1] = firstRow[f] + static_cast<std::size_t>(nodeCount(f));
    constexpr std::size_t kFibersPerChunk = 256;
    const std::size_t chunks = (fiberCount + kFibersPerChunk - 1) / kFibersPerChunk;
    impl_->visit([&](const auto& p) {
        constexpr std::size_t kLanes = std::decay_t<decltype(p)>::kLanes;
        impl_->workers->parallelFor(chunks, [&](std::size_t chunk) {
            const std::size_t end = std::min(fiberCount, (chunk + 1) * kFibersPerChunk);
            for (std::size_t f = chunk * kFibersPerChunk; f < end; ++f) {
                const std::size_t lane = p.lane(FiberId(f));
                const std::size_t first = p.slot(FiberId(f), 0);
                std::size_t at = firstRow[f];
                for (std::size_t i = firstRow[f]; i < firstRow[f + 1]; ++i, ++at)
                    out[at] = p.position(first + (i - firstRow[f]) * kLanes, lane);
            }
        });
    });
}

NodeFrame World::nodeFrame(FiberId fiber, int node) const {
    const FiberDesc& f = impl_->fibers.at(fiber);
    const glm::dquat g = impl_->visit([&](const auto& p) {
        const std::size_t o = p.slot(fiber, node);
        return glm::dquat(p.state.frameW[o], p.state.frameX[o], p.state.frameY[o],
                          p.state.frameZ[o]);
    });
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
    NodeFrame frame;
    frame.tangent = glm::normalize(g * tangent);
    frame.normal = glm::normalize(g * normal);
    frame.binormal = glm::cross(frame.tangent, frame.normal);
    return frame;
}

Vec3 World::rootForce(FiberId fiber) const {
    return impl_->visit([&](const auto& p) {
        const std::size_t lane = p.lane(fiber);
        return Vec3{p.state.rootForceX[lane], p.state.rootForceY[lane], p.state.rootForceZ[lane]};
    });
}

double World::transmittedMoment(FiberId fiber, int node) const {
    return impl_->visit(
        [&](const auto& p) { return static_cast<double>(p.state.moment[p.slot(fiber, node)]); });
}

double World::maxSegmentLengthError() const {
    return impl_->visit([](const auto& p) {
        constexpr int kLanes = std::decay_t<decltype(p)>::kLanes;
        double worst = 0.0;
        for (const auto& b : p.model.blocks) {
            for (int l = 0; l < b.activeLanes; ++l) {
                const int broken = p.state.brokenAt[b.laneBase + static_cast<std::size_t>(l)];
                // Segments still attached to the root; a broken-off piece drifts rigidly, where
                // its lengths are only as exact as its distance from the root allows.
                for (int i = 1; i < std::min(b.nodeCount, broken); ++i) {
                    const std::size_t o =
                        b.base + static_cast<std::size_t>(i) * kLanes + static_cast<std::size_t>(l);
                    const std::size_t q = o - kLanes;
                    const double dx = double(p.state.posX[o]) - double(p.state.posX[q]);
                    const double dy = double(p.state.posY[o]) - double(p.state.posY[q]);
                    const double dz = double(p.state.posZ[o]) - double(p.state.posZ[q]);
                    const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
                    const double rest =
                        p.model.length[b.modelBase + static_cast<std::size_t>(i) * kLanes +
                                       static_cast<std::size_t>(l)];
                    worst = std::max(worst, std::abs(length - rest) / rest);
                }
            }
        }
        return worst;
    });
}

const FiberDesc& World::fiberDesc(FiberId fiber) const {
    return impl_->fibers.at(fiber);
}

}  // namespace anemone
