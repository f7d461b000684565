// The solver's data layout: fibers of one node count packed side by side in SIMD lanes.
//
// Lane l of block b is one fiber; every per-node array of the state is indexed
//     block.base + node * kLanes + lane
// and every per-node array of the model block.modelBase + node * kLanes + lane (blocks of
// identical fibers share one model slice), so that the inner loop of every stage runs over kLanes
// fibers at the same node, contiguous in memory (structure of arrays). Unused lanes of a partly
// filled block repeat lane 0's fiber; their results are never read. Threads split the blocks, never
// one chain.
//
// The layout exists in two precisions (decision 0007): double, the reference, 8 lanes; and float,
// the fast path, 16 lanes. Both are 64 bytes of one array per node of a block, and every array
// starts on a cache line (LaneArray), so that such a row is exactly one line. Node positions are
// stored relative to the fiber's root, so that float keeps a segment's length to its own
// precision however far from the origin the fiber stands.
#pragma once

#include <anemone/fiber.hpp>
#include <anemone/field.hpp>
#include <anemone/obstacles.hpp>
#include <anemone/settings.hpp>

#include <glm/geometric.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "../core/cache_line.hpp"
#include "../field/snapshot.hpp"

namespace anemone::detail {

class CullIndex;

/// The drag coefficient of a cylinder across the flow below Re = 5e5 (eq. 7), which the
/// quadratic drag uses and the linear drag's skin friction is scaled by.
inline constexpr double kCylinderDragCoefficient = 1.2;

/// Lanes per block: 64 bytes of one array (8 doubles, 16 floats).
template <class Real>
inline constexpr int kLanesOf = static_cast<int>(64 / sizeof(Real));

template <int kWidth>
struct FiberBlockT {
    std::size_t base = 0;  ///< first slot of node 0 in the state
    /// First entry of node 0 in the model's per-node arrays. Blocks of identical fibers (same
    /// shape relative to the root, radii, stiffness: a grid, a benchmark meadow) share one.
    std::size_t modelBase = 0;
    std::size_t laneBase = 0;  ///< first entry of the per-lane arrays (block index * kWidth)
    /// 0 for fibers rooted in the world; 1 + the parent's level for fibers anchored on another
    /// fiber's node. Levels are stepped in order, so a parent has always moved first.
    int level = 0;
    /// Interpolated fibers (figure 18): not simulated, bent as the blend of their guides.
    bool interpolated = false;
    int nodeCount = 0;
    int activeLanes = 0;
    std::array<FiberId, kWidth> fibers{};  ///< fibers[l] for l < activeLanes
};

/// What a fiber is: constant once packed. Per-node arrays indexed from a block's modelBase
/// (shared by identical blocks), per-lane arrays (nblock * kLanes x 1).
template <class Real>
struct FiberModelT {
    static constexpr int kLanes = kLanesOf<Real>;
    std::vector<FiberBlockT<kLanes>> blocks;
    // Rest direction of the segment N_{i-1}N_i in the fiber's root frame (unit). Node 0 holds
    // segment 1's, the root's axis.
    LaneArray<Real> restX, restY, restZ;
    LaneArray<Real> length;         ///< L_i, m; node 0 holds L_1 (docs/paper-map.md#root-segment)
    LaneArray<Real> inverseLength;  ///< 1 / L_i, 1/m: the pass multiplies, never divides
    LaneArray<Real> radius;         ///< r_i, m
    /// Paper: 1 / (k_i L_i) = 1 / (r_i^n K L_i), 1/N: tan a_i per newton across the segment (eq.
    /// 10-11). Beam: l_i / (E I_{i-1}), rad per N m: joint i's turn per unit of bending moment.
    LaneArray<Real> bendCompliance;
    LaneArray<Real> dragArea;  ///< A_i = 1/2 rho L_i r_i, kg/m (eq. 9); node 0 uses L_1
    /// (rho_fiber - rho_fluid) pi r_i^2 L_i, kg: times gravity, the node's weight less buoyancy.
    LaneArray<Real> buoyantMass;
    /// (rho_fiber + rho_fluid) pi r_i^2 L_i, kg: the node's mass plus the added mass of the water
    /// it drags along (a cylinder moving across its axis). Dynamic mode.
    LaneArray<Real> nodeMass;
    // Anchoring (docs/paper-map.md#anchoring), per lane: the slot of the node the root rides on
    // (-1: fixed in the world) and that fiber's lane, and the root's offset from it in that node's
    // rest frame, m.
    LaneArray<std::int64_t> anchorSlot, anchorLane;
    LaneArray<Real> anchorOffsetX, anchorOffsetY, anchorOffsetZ;
    LaneArray<Real> breakingForceSquared;  ///< per lane, N^2 (infinity = never breaks)
    /// Per lane: the fiber's length, sum of L_i, m (the scale of the quasi-static flip test).
    LaneArray<Real> span;
    /// Interpolated lanes: the state slots and model entries of node 0 of up to kGuides guides
    /// and their weights (nlane * kGuides, empty when no fiber is interpolated); a weight of 0
    /// marks an unused guide.
    static constexpr int kGuides = 4;
    std::vector<std::int64_t> guideSlot, guideModelSlot;
    std::vector<Real> guideWeight;
    bool breakingEnabled = false;  ///< any finite threshold
};

/// What changes every step. Per-slot arrays unless marked per lane.
template <class Real>
struct FiberStateT {
    // Per lane: root position (m) and orientation (unit quaternion w, x, y, z), and the root's axis
    // in the world (the orientation applied to node 0's rest direction). Constant for a root fixed
    // in the world; carried by the parent node for an anchored one.
    LaneArray<Real> rootX, rootY, rootZ, rootQw, rootQx, rootQy, rootQz;
    LaneArray<Real> rootAxisX, rootAxisY, rootAxisZ;
    /// Node positions relative to the fiber's root (root + pos is the world position), m.
    LaneArray<Real> posX, posY, posZ;
    /// Direction of segment i in the frame of node i-1 (unit): the joint's state
    /// (docs/paper-map.md#joint-state).
    LaneArray<Real> localX, localY, localZ;
    /// Frame G_i of node i (unit quaternion): maps the rest shape's directions to the current
    /// ones, built from the root by minimal rotations (twist-free,
    /// docs/paper-map.md#twist-free-frames, #curved-rest-shapes).
    LaneArray<Real> frameW, frameX, frameY, frameZ;
    LaneArray<Real> externalX, externalY, externalZ;  ///< host forces, N
    LaneArray<Real> moment;  ///< |M(N_i)| = |F_T| L_i, N m (beam law: the bending moment)
    LaneArray<Real> rootForceX, rootForceY, rootForceZ;  ///< per lane, N
    /// Dynamic mode: the joint as the spring elongation over length T = tan(a) * bend direction
    /// (u / L of eq. 10), in node i-1's frame, perpendicular to the rest direction, and its rate.
    /// Empty until the dynamic mode first runs (jointsToSpringElongations).
    LaneArray<Real> tanX, tanY, tanZ, rateX, rateY, rateZ;
    /// Per lane: the first detached node (nodeCount while whole), and the node that broke in the
    /// last step (-1 if none).
    LaneArray<int> brokenAt, newBreak;
    /// Per lane: how often a ceiling or a non-finite guard fired in the last step.
    LaneArray<std::uint32_t> clampHits, guardHits;
    /// Paper mode, per lane (docs/paper-map.md#adaptive-relaxation): the fraction of the step's
    /// relaxation this fiber takes (1 until its solve first flips) and the most it may take back,
    /// the tip's move in the last pass, relative to the root, whether that move went back along
    /// the one before, and how often the fiber flipped in the last step.
    LaneArray<Real> relaxationScale, relaxationCeiling, tipMoveX, tipMoveY, tipMoveZ;
    LaneArray<Real> tipReversed;  ///< 1 or 0 (a Real, so that the test runs in the lanes)
    LaneArray<std::uint32_t> flipHits;
};

/// Calls f on every array of a state, whatever its element type: the one list of them.
template <class State, class F>
void forEachStateArray(State& s, F&& f) {
    for (auto* a : {&s.rootX,
                    &s.rootY,
                    &s.rootZ,
                    &s.rootQw,
                    &s.rootQx,
                    &s.rootQy,
                    &s.rootQz,
                    &s.rootAxisX,
                    &s.rootAxisY,
                    &s.rootAxisZ,
                    &s.posX,
                    &s.posY,
                    &s.posZ,
                    &s.localX,
                    &s.localY,
                    &s.localZ,
                    &s.frameW,
                    &s.frameX,
                    &s.frameY,
                    &s.frameZ,
                    &s.externalX,
                    &s.externalY,
                    &s.externalZ,
                    &s.moment,
                    &s.rootForceX,
                    &s.rootForceY,
                    &s.rootForceZ,
                    &s.tanX,
                    &s.tanY,
                    &s.tanZ,
                    &s.rateX,
                    &s.rateY,
                    &s.rateZ,
                    &s.relaxationScale,
                    &s.relaxationCeiling,
                    &s.tipMoveX,
                    &s.tipMoveY,
                    &s.tipMoveZ,
                    &s.tipReversed}) {
        f(*a);
    }
    for (auto* a : {&s.brokenAt, &s.newBreak}) f(*a);
    for (auto* a : {&s.clampHits, &s.guardHits, &s.flipHits}) f(*a);
}

/// Where a fiber sits in a packing.
struct LaneSlot {
    std::uint32_t block = 0;
    int lane = 0;
};

/// The packed fibers in one precision: model, state, and every fiber's place.
template <class Real>
struct Packing {
    static constexpr int kLanes = kLanesOf<Real>;
    FiberModelT<Real> model;
    FiberStateT<Real> state;
    std::vector<LaneSlot> slots;  ///< per fiber
    int maxLevel = 0;             ///< deepest anchoring level of any block

    [[nodiscard]] std::size_t lane(FiberId fiber) const {
        const LaneSlot& s = slots.at(fiber);
        return model.blocks[s.block].laneBase + static_cast<std::size_t>(s.lane);
    }
    /// Throws std::out_of_range for a node past the fiber's.
    [[nodiscard]] std::size_t slot(FiberId fiber, int node) const;
    /// The node's world position.
    [[nodiscard]] Vec3 position(std::size_t slot, std::size_t lane) const {
        return {static_cast<double>(state.rootX[lane]) + static_cast<double>(state.posX[slot]),
                static_cast<double>(state.rootY[lane]) + static_cast<double>(state.posY[slot]),
                static_cast<double>(state.rootZ[lane]) + static_cast<double>(state.posZ[slot])};
    }
};

/// Groups fibers by node count (ties by id, so the layout never depends on anything but the
/// fibers) and fills blocks of kLanes lanes, every fiber at rest, with the model of the bending
/// law (the compliances, and how loads and masses are lumped at the nodes).
template <class Real>
void pack(std::span<const FiberDesc> fibers, double fluidDensity, BendingLaw bending,
          Packing<Real>& out);

/// Dynamic mode keeps each joint as T = local / (local . rest) - rest, at rest rate. Allocates
/// those arrays the first time.
template <class Real>
void jointsToSpringElongations(Packing<Real>& packing);

using FiberBlock = FiberBlockT<kLanesOf<double>>;
using FiberModel = FiberModelT<double>;
using FiberState = FiberStateT<double>;

/// What a pass reads besides the blocks, for one step: the world's settings, the values derived
/// from them once per step, and the step's surroundings. World::Impl::step fills every field; no
/// default here repeats a setting's.
struct SolverConstants {
    const FluidSettings* fluid = nullptr;
    const SolverSettings* solver = nullptr;
    InstructionSet instructionSet = InstructionSet::Baseline;  ///< resolved, never Best
    /// Paper: the fraction of the way to the target taken per pass, adapted to the step's length.
    double relaxation = 0.0;
    double maxTurnChord = 0.0;  ///< Paper: the chord 2 sin(maxJointTurn / 2) of the largest turn
    double reynoldsPerSpeedRadius = 0.0;   ///< rho * 2 / mu: Re = this * |V| * r (eq. 8)
    const Obstacles* obstacles = nullptr;  ///< terrain and rocks, or none
    /// Culling of the pass's snapshot (docs/paper-map.md#culling), or none: the exact field.
    const CullIndex* cull = nullptr;
    bool externalForces = false;  ///< any host force set: otherwise the solver reads none
    BendingLaw bending = BendingLaw::Paper;
    /// The drag acts on the flow across each segment, with skin friction along it
    /// (DragDirection::Normal as the bending law resolves it); else on the whole flow.
    bool normalDrag = false;
    /// Normal drag: skin friction's coefficient on the drag area A, times |V_t| V_t (quadratic)
    /// or V_t (linear).
    double skinFriction = 0.0;
};

/// The spring elongation T = e / (e . r) - r of a joint whose direction is e and rest direction r
/// (both unit): tan(a) times the unit direction of the bend, the Dynamic mode's joint state. Past
/// 90 degrees (a contact can hold a joint there) T cannot express the angle: it is then the
/// saturated 1e6 in the bend's direction.
inline Vec3 springElongation(Vec3 e, Vec3 r) {
    const double cosine = glm::dot(e, r);
    if (cosine > 1e-6) return e / cosine - r;
    const Vec3 across = e - cosine * r;
    const double acrossNorm = glm::length(across);
    return acrossNorm > 0.0 ? across * (1e6 / acrossNorm) : Vec3{0, 0, 0};
}

/// One pass over a block: move anchored roots with their parent nodes, sample the field, the
/// top-to-root force pass (eq. 9-13), the joint update, the rebuild root to top. A step is one
/// pass per snapshot (Paper: `iterations` passes at the step's time; Dynamic: one per substep).
/// `passDuration` is the time the pass covers (s): the Dynamic substep, and the drift of detached
/// pieces. Counters and breaks accumulate in the state until the world collects them.
template <class Real>
void stepBlock(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
               FiberStateT<Real>& state, const SnapshotData& snapshot, double passDuration,
               const SolverConstants& constants);

/// Bends an interpolated block as the weighted blend of its guides' bends: each joint's spring
/// elongation T = local / (local . rest) - rest is blended, then the fiber is rebuilt from its root
/// with its own rest directions and lengths (so its lengths stay exact too).
template <class Real>
void interpolateBlock(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
                      FiberStateT<Real>& state);

}  // namespace anemone::detail
