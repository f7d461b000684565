// The world: fibers, the flow field, and the solver that moves the fibers. This is the embeddable
// entry point: build one in code (or from a scene file with anemone/scene.hpp), call step() every
// frame, read node positions and frames, move singularities from the host.
#pragma once

#include <anemone/fiber.hpp>
#include <anemone/field.hpp>
#include <anemone/obstacles.hpp>
#include <anemone/settings.hpp>

#include <glm/mat3x3.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace anemone {

/// Everything needed to build a world, with no file involved.
struct WorldDesc {
    WorldSettings settings;
    std::vector<FiberDesc> fibers;
    FlowField field;
    Obstacles obstacles;  ///< terrain and rocks the fiber nodes are kept out of
};

/// The seabed the description's water flows over: its obstacles (shared, read-only) and its
/// settings' SeabedSettings. World(desc) gives its field this, whatever desc.field.seabed holds,
/// so that the water always flows round the world's own terrain and rocks; the scene loader sets
/// desc.field.seabed to it too, for what samples the field without a World (anemone field,
/// export-field).
/// Its canopy is the fibers' rest shapes' (CanopySettings; a World rebuilds it every step).
[[nodiscard]] Seabed seabedOf(const WorldDesc& desc);
/// Whether seabedOf(desc) shapes the flow (Seabed::shapesTheFlow), without building it.
[[nodiscard]] bool seabedShapesTheFlow(const WorldDesc& desc);
/// The most columns a canopy may have (CanopySettings::columnSize over the terrain): World(desc)
/// refuses more, the scene loader as many as the memory budget does not hold.
inline constexpr std::size_t kMaxCanopyColumns = 100'000'000;

/// Whether fibers with these settings and obstacles have a canopy the water feels (a terrain,
/// and CanopyShelter::Exponential): then every fiber's shape shapes the flow every other one feels.
[[nodiscard]] bool hasCanopy(const WorldSettings& settings, const Obstacles& obstacles);

/// Which fibers move together. A fiber, the fiber it is anchored on and the guides it follows
/// share a family (transitively); the id is the family's smallest fiber index. Families meet only
/// through the analytic field, so a run splits by families into independent runs that give the
/// same bits (distributed bakes, docs/python.md). Under a canopy (hasCanopy) they also meet
/// through it, which every fiber shapes: all are one family.
[[nodiscard]] std::vector<FiberId> fiberFamilies(const WorldDesc& desc);

/// The description with only `fibers` (increasing indices, whole families), their anchors and
/// guides renumbered; the field, obstacles and settings as they are. Throws
/// std::invalid_argument when the selection is not increasing or splits a family.
[[nodiscard]] WorldDesc selectFibers(const WorldDesc& desc, std::span<const FiberId> fibers);

/// A fiber that broke (paper section 4.3): nodes `node`..top detached at `time`.
struct FiberBreak {
    FiberId fiber = 0;
    int node = 0;
    double time = 0.0;
};

/// What happened during a step. Numerical trouble is reported here, never thrown.
struct StepReport {
    enum Flag : unsigned {
        kClampFired = 1u << 0,  ///< a joint's tan(a) or spring elongation hit its ceiling (1e100)
        kNanGuarded = 1u << 1,  ///< a non-finite force or velocity was replaced by zero
        kFiberBroke = 1u << 2,  ///< a fiber broke (see `breaks`)
        /// Paper mode: some fiber's solve flipped back and forth instead of converging; its
        /// relaxation was cut (see `unsettledCount`, docs/paper-map.md#adaptive-relaxation)
        kUnsettled = 1u << 3,
    };
    double time = 0.0;  ///< simulated time after the step, s
    std::uint64_t nodeSteps = 0;
    unsigned flags = 0;
    std::uint64_t clampCount = 0;  ///< joint updates that hit a ceiling
    std::uint64_t nanGuardCount = 0;
    /// Fibers whose quasi-static solve flipped during this step (not yet converged)
    std::uint64_t unsettledCount = 0;
    std::vector<FiberBreak> breaks;  ///< fibers that broke during this step

    [[nodiscard]] bool ok() const { return flags == 0; }
};

/// An orthonormal frame at a node: `tangent` along the segment that ends at the node (the root's
/// rest direction for node 0); `normal` and `binormal` carried twist-free from the root
/// (docs/paper-map.md#twist-free-frames).
struct NodeFrame {
    Vec3 tangent{0, 0, 1};
    Vec3 normal{1, 0, 0};
    Vec3 binormal{0, 1, 0};
};

/// A world's motion at one time: everything a step changes (node positions, joints, frames, the
/// dynamic mode's rates, breaks, the clock), and nothing it does not (fibers, field, settings).
/// Cheap to keep a few of: about 100 bytes per node in double, half in single (bytes()).
class WorldState {
public:
    WorldState();
    ~WorldState();
    WorldState(const WorldState&);
    WorldState& operator=(const WorldState&);
    WorldState(WorldState&&) noexcept;
    WorldState& operator=(WorldState&&) noexcept;

    [[nodiscard]] double time() const;  ///< s; 0 for an empty state
    [[nodiscard]] bool empty() const;
    [[nodiscard]] std::size_t bytes() const;  ///< memory held

private:
    friend class World;
    struct Data;
    std::unique_ptr<Data> data_;
};

/// The fastest kernels this processor runs (never InstructionSet::Best).
[[nodiscard]] InstructionSet bestInstructionSet();
/// The set that the compiler's flags give every function of this build (Baseline for a plain
/// x86-64 build, Avx512 for one built with -march=native on such a machine).
[[nodiscard]] InstructionSet compiledInstructionSet();

class World {
public:
    World();
    explicit World(const WorldSettings& settings);
    explicit World(const WorldDesc& desc);
    ~World();
    World(World&&) noexcept;
    World& operator=(World&&) noexcept;
    /// A copy steps exactly as the original would (the same bits): fibers, field, settings and
    /// motion are copied; the thread pool is its own.
    World(const World& other);
    World& operator=(const World& other);

    // ---- building -------------------------------------------------------------------------
    /// Adds a fiber at rest. Throws std::invalid_argument (with the reason) for a bad description.
    FiberId addFiber(const FiberDesc& fiber);
    /// The field, to add or edit singularities and carriers at any time, between steps. A game
    /// drives a singularity every frame with, e.g., field().singularities[i].center.set(p).
    [[nodiscard]] FlowField& field();
    [[nodiscard]] const FlowField& field() const;
    [[nodiscard]] const WorldSettings& settings() const;
    [[nodiscard]] const Obstacles& obstacles() const;
    /// Changes the thread count (0 = all cores). Results do not depend on it.
    void setThreadCount(int threads);
    /// Changes the solver mode between steps; the fibers keep their current shape.
    void setSolverMode(SolverMode mode);

    // ---- stepping -------------------------------------------------------------------------
    /// Advances by the solver's time step.
    StepReport step();
    /// Advances simulated time by dt (s, > 0): the field is evaluated at the new time and the
    /// fibers take one solver step (settings().solver.iterations passes) towards it.
    StepReport step(double dt);
    [[nodiscard]] double time() const;

    // ---- saved state ----------------------------------------------------------------------
    /// The motion now. Restoring it later (in this world or a copy of it) and stepping gives the
    /// same bits as stepping on from here without interruption, whatever happened in between,
    /// so a host scrubs back without simulating from t = 0.
    [[nodiscard]] WorldState saveState() const;
    /// Puts the world back at a saved state. The field and the settings stay as they are now:
    /// an edit made since applies from the restored time on. The state may come from another
    /// world with the same fibers (node counts, anchors, guides), e.g. the same scene with other
    /// stiffnesses. Throws std::invalid_argument for any other (other fibers or another
    /// precision).
    void restoreState(const WorldState& state);

    /// The kernels' instruction set that steps run with (never InstructionSet::Best).
    [[nodiscard]] InstructionSet instructionSet() const;

    /// An extra force on one node (N, world), added to the drag in eq. 13 until changed.
    void setExternalForce(FiberId fiber, int node, Vec3 force);
    void clearExternalForces();

    // ---- reading --------------------------------------------------------------------------
    [[nodiscard]] std::size_t fiberCount() const;
    [[nodiscard]] int nodeCount(FiberId fiber) const;
    [[nodiscard]] std::size_t totalNodeCount() const;
    [[nodiscard]] Vec3 nodePosition(FiberId fiber, int node) const;
    /// Writes nodeCount(fiber) positions into out.
    void copyNodePositions(FiberId fiber, std::span<Vec3> out) const;
    /// Writes every node's position, fiber after fiber (totalNodeCount() of them), into out: the
    /// bulk read for hosts that copy the whole world every frame.
    void copyAllNodePositions(std::span<Vec3> out) const;
    [[nodiscard]] NodeFrame nodeFrame(FiberId fiber, int node) const;
    /// The force carried to the root (N): what the chain transmits plus the drag at the root
    /// (docs/paper-map.md#root-segment). A breaking threshold would test this.
    [[nodiscard]] Vec3 rootForce(FiberId fiber) const;
    /// The first detached node of a broken fiber, or nodeCount(fiber) while it is whole.
    [[nodiscard]] int brokenAt(FiberId fiber) const;
    /// |M| = |F_T| L at each node (N m), eq. 12: the transmitted moment of figure 11. Under the
    /// beam law, the bending moment about the node below, |sum_{j >= i} (N_j - N_{i-1}) x F_j|.
    [[nodiscard]] double transmittedMoment(FiberId fiber, int node) const;
    /// Largest |(|N_i N_{i-1}| - L_i)| / L_i over every segment still attached, now.
    [[nodiscard]] double maxSegmentLengthError() const;
    /// The fiber's description as added.
    [[nodiscard]] const FiberDesc& fiberDesc(FiberId fiber) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace anemone
