// The world: fibers, the flow field, and the solver that moves the fibers. This is the embeddable
// entry point: build one in code (or from a scene file with anemone/scene.hpp), call step() every
// frame, read node positions and frames, move singularities from the host.
#pragma once

#include <anemone/fiber.hpp>
#include <anemone/field.hpp>
#include <anemone/obstacles.hpp>

#include <glm/mat3x3.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace anemone {

enum class DragModel {
    Linear,     ///< eq. 9, the paper's choice: F = A V, A = 1/2 rho L r
    Quadratic,  ///< eq. 6-8: F = 1/2 rho |V|^2 L 2r C_D(Re) V/|V|, Re = rho |V| 2r / mu
};

enum class SolverMode {
    Paper,  ///< the paper's quasi-static algorithm (section 4), with relaxation (SPEC 3.13)
    /// Inertia, implicit spring-dampers and drag damping: sways, overshoots and settles, and has
    /// the same equilibrium as Paper (docs/dynamic-mode.md).
    Dynamic,
};

/// The solver's arithmetic (decision 0007, docs/performance.md).
enum class Precision {
    Double,  ///< the reference: double precision, 8 fibers per SIMD block
    /// The fast path: float, 16 fibers per block, the same equations. Node positions are kept
    /// relative to each fiber's root, so a segment's length holds to float precision (~1e-7 of
    /// the fiber's size) wherever the fiber stands; shapes follow the double path to about 1e-4
    /// of a fiber's length (a test on every shipped scene).
    Single,
};

struct FluidSettings {
    double density = 1025.0;     ///< rho, kg/m^3 (sea water; the paper used 1000)
    double viscosity = 1.15e-3;  ///< mu, N s/m^2 (only the quadratic drag uses it)
    DragModel drag = DragModel::Linear;
    Vec3 gravity{0, 0, -9.81};  ///< m/s^2; acts on the difference of fiber and fluid density
};

struct SolverSettings {
    SolverMode mode = SolverMode::Paper;
    double timeStep = 0.05;  ///< s, the paper's 50 ms; step() with no argument advances by this
    /// Fraction of the way to the new equilibrium shape taken per 50 ms (SPEC 3.13). 1 is the
    /// paper's literal update, which oscillates under strong forces; smaller is calmer. For steps
    /// shorter than 50 ms the per-step fraction is reduced so that the response per second of
    /// simulated time does not depend on the step.
    double relaxation = 0.5;
    int iterations = 1;  ///< Paper: force/bend/rebuild passes per step, >= 1
    /// Paper: the largest turn of a joint in one pass, rad (pi = no limit, the literal update).
    /// Under saturating loads it keeps the chain from curling into a folded fixed point.
    double maxJointTurn = 0.15;
    int substeps = 10;  ///< Dynamic: fixed substeps per step (5 ms each for the 50 ms step)
    /// Dynamic: damping ratio of each joint's spring besides the drag's own damping (tissue
    /// losses), >= 0.
    double structuralDamping = 0.1;
    int threads = 0;  ///< worker threads; 0 = all cores
    /// Culling (SPEC 3.19, docs/performance.md), m/s; 0 = off: every singularity reaches every
    /// node, the exact field. Above 0, a local singularity reaches as far as its nominal speed
    /// |Phi| / d^2 stays above this; its contribution is windowed smoothly to zero between half
    /// that reach and the reach, and blocks of fibers beyond it skip it. The field then differs
    /// from the exact one by at most 4 cullSpeed per local singularity, and nothing pops.
    double cullSpeed = 0.0;
    /// Double: the reference; Single: about twice as fast, for games (fixed when the world first
    /// steps or is read).
    Precision precision = Precision::Double;
};

struct WorldSettings {
    FluidSettings fluid;
    SolverSettings solver;
};

/// Everything needed to build a world, with no file involved.
struct WorldDesc {
    WorldSettings settings;
    std::vector<FiberDesc> fibers;
    FlowField field;
    Obstacles obstacles;  ///< terrain and rocks the fiber nodes are kept out of
};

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
    };
    double time = 0.0;  ///< simulated time after the step, s
    std::uint64_t nodeSteps = 0;
    unsigned flags = 0;
    std::uint64_t clampCount = 0;  ///< joint updates that hit a ceiling
    std::uint64_t nanGuardCount = 0;
    std::vector<FiberBreak> breaks;  ///< fibers that broke during this step

    [[nodiscard]] bool ok() const { return flags == 0; }
};

/// An orthonormal frame at a node: `tangent` along the segment that ends at the node (the root's
/// rest direction for node 0); `normal` and `binormal` carried twist-free from the root
/// (SPEC 3.14).
struct NodeFrame {
    Vec3 tangent{0, 0, 1};
    Vec3 normal{1, 0, 0};
    Vec3 binormal{0, 1, 0};
};

class World {
public:
    World();
    explicit World(const WorldSettings& settings);
    explicit World(const WorldDesc& desc);
    ~World();
    World(World&&) noexcept;
    World& operator=(World&&) noexcept;
    World(const World&) = delete;
    World& operator=(const World&) = delete;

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
    [[nodiscard]] NodeFrame nodeFrame(FiberId fiber, int node) const;
    /// The force carried to the root (N): what the chain transmits plus the drag at the root
    /// (SPEC 3.7). A breaking threshold would test this.
    [[nodiscard]] Vec3 rootForce(FiberId fiber) const;
    /// The first detached node of a broken fiber, or nodeCount(fiber) while it is whole.
    [[nodiscard]] int brokenAt(FiberId fiber) const;
    /// |M| = |F_T| L at each node (N m), eq. 12: the transmitted moment of figure 11.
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
