// The fiber solver's pass over one block: the paper's algorithm (Aliaga & Larboulette 2009, section
// 4) as docs/paper-map.md reads it, in two modes that share the force pass and differ in how a
// joint moves.
//
//   for each node from the top down to the root (eq. 13):
//       F(N_i)   = A_i V(N_i) + W_i + E_i + F_L(N_{i+1}) + F_M(N_i)   net force (W weight less
//                                                                      buoyancy, E host force)
//       F_L, F_T = parts of F along / across the segment N_{i-1}N_i
//       tan a_i  = |F_T| / (k_i L_i),  k_i = r_i^n K                   bending angle (eq. 10-11)
//       M(N_i)   = L_i (d_i x F_T),   |M| = |F_T| L_i                  moment (#moment-vector)
//       F_M(N_{i-1}) = |M| / L_{i-1} * unit(N_{i-1}N_{i-2} x M)        transmitted force (eq. 12)
//   then positions are rebuilt from the fixed root to the top (#joint-state).
//
// A joint's state is the direction `local` of segment i in the frame of node i-1. The target of
// eq. 10 is the rest direction r turned by a_i towards F_T taken into that frame
// (#bend-direction): with T = tan(a_i) * (unit part of F_T across r), target = normalize(r + T).
//   Paper:   local <- normalize((1 - w) local + w target), a relaxed fixed-point step
//            (#relaxation).
//   Dynamic: the joint's spring elongation T (u / L in eq. 10's F = k u) has inertia and damping:
//            m_eff T'' = k (T_target - T) - c_eff T' - 2 zeta sqrt(k m_eff) T', with m_eff and
//            c_eff the mass and drag coefficient of everything above the joint (the nodes whose
//            forces the joint carries), integrated by backward Euler, which is unconditionally
//            stable for any step (docs/dynamic-mode.md). At rest T = T_target: the same
//            equilibrium as Paper.
// Positions are N_i = N_{i-1} + L_i G_{i-1} local_i, so every segment keeps its length and the
// root never moves; G_i = G_{i-1} * minimalRotation(rest_i -> local_i) carries frames without
// twist. Nodes above a break drift with the flow at the break node's velocity. (#name: an anchor
// in docs/paper-map.md.)
//
// The pass over a block is BlockPass::run, one function per stage; the two modes differ only in
// their JointPolicy. This header is included by each file that builds the pass for one
// instruction set: fiber_solver.cpp (the plain build, and stepBlock, which picks a build at run
// time), fiber_pass_avx2.cpp and fiber_pass_avx512.cpp. Everything in it has internal linkage,
// so the builds never share a function compiled for another set (core/instruction_set.hpp).
#pragma once

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "../collision/contact_response.hpp"
#include "../core/cosine.hpp"
#include "../core/instruction_set.hpp"
#include "../core/vectorize.hpp"
#include "../field/culling.hpp"
#include "../field/field_kernels.hpp"
#include "beam_dynamics.hpp"
#include "fiber_blocks.hpp"
#include "joint_math.hpp"

namespace anemone::detail {

template <class Real>
using PassFunction = void (*)(const FiberBlockT<kLanesOf<Real>>&, const FiberModelT<Real>&,
                              FiberStateT<Real>&, const SnapshotData&, double,
                              const SolverConstants&);

/// The builds of the pass for one instruction set: one function per (drag, mode, breaking), in
/// `drag`/`mode`/`breaking` order (passOf picks). Defined by the file that builds that set.
template <class Real>
PassFunction<Real> avx2PassFor(DragModel drag, SolverMode mode, bool breaking);
template <class Real>
PassFunction<Real> avx512PassFor(DragModel drag, SolverMode mode, bool breaking);

namespace {

// The lane loops: kLanes fibers at the same node, independent of each other. Every kernel below
// is written once for a scalar type Real (double: the reference; float: the fast path, decision
// 0007); literals are Real(...) so that float code never widens to double.
#define ANEMONE_LANES ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l)

// Drag at a node (eq. 9 linear, or eq. 6-8 quadratic), N, and its slope dF/dv across the flow
// (kg/s), the damping the drag gives a node moving through still water. `reynoldsPerSpeedRadius`
// is rho * 2 / mu.
template <DragModel kDrag, class Real>
inline void dragForce(Real reynoldsPerSpeedRadius, Real area, Real radius, Real vx, Real vy,
                      Real vz, Real& fx, Real& fy, Real& fz, Real& slope) {
    if constexpr (kDrag == DragModel::Linear) {
        fx = area * vx;
        fy = area * vy;
        fz = area * vz;
        slope = area;
    } else {
        // 1/2 rho |V|^2 L 2r C_D V/|V| = 2 A C_D |V| V, Re = rho |V| 2r / mu (eq. 8, corrected).
        const Real speed = std::sqrt(vx * vx + vy * vy + vz * vz);
        const Real reynolds = reynoldsPerSpeedRadius * speed * radius;
        const Real dragCoefficient =
            reynolds < Real(5e5) ? Real(kCylinderDragCoefficient) : Real(0.5);  // eq. 7
        const Real scale = Real(2) * area * dragCoefficient * speed;
        fx = scale * vx;
        fy = scale * vy;
        fz = scale * vz;
        slope = scale;
    }
}

// Drag with a direction (docs/validation.md#drag-direction): with kNormal, the drag law acts on
// the flow's part across the unit segment direction d and skin friction `friction` A |V_t| V_t
// (quadratic; linear: friction A V_t) on its part along d; otherwise the law acts on the whole
// flow, bit for bit as dragForce. The slope is the law's across the segment (a joint moves its
// node across).
template <DragModel kDrag, bool kNormal, class Real>
inline void directedDrag(Real friction, Real reynoldsPerSpeedRadius, Real area, Real radius,
                         Real vx, Real vy, Real vz, Real dx, Real dy, Real dz, Real& fx, Real& fy,
                         Real& fz, Real& slope) {
    if constexpr (!kNormal) {
        dragForce<kDrag>(reynoldsPerSpeedRadius, area, radius, vx, vy, vz, fx, fy, fz, slope);
    } else {
        const Real along = vx * dx + vy * dy + vz * dz;
        const Real tx = along * dx, ty = along * dy, tz = along * dz;
        dragForce<kDrag>(reynoldsPerSpeedRadius, area, radius, vx - tx, vy - ty, vz - tz, fx, fy,
                         fz, slope);
        const Real skin =
            kDrag == DragModel::Linear ? friction * area : friction * area * std::abs(along);
        fx += skin * tx;
        fy += skin * ty;
        fz += skin * tz;
    }
}

// Ceiling of tan(a) and of the spring elongation T: keeps every cosine, sine and product finite
// for any force (its square stays finite); a joint there is bent 90 degrees to within 1e-18 rad.
template <class Real>
inline constexpr Real kMaxTangent = std::is_same_v<Real, float> ? Real(1e18) : Real(1e100);

// Beam: the largest turn of one joint, rad (tan = 1e3): a joint stands for a short piece of
// fiber, so only a load that folds the fiber back on itself reaches it.
template <class Real>
inline constexpr Real kMaxBeamAngle = Real(1.5697963);

// x - x is 0 for a finite x and NaN otherwise: a finiteness test that vectorises.
template <class Real>
inline bool finite3(Real x, Real y, Real z) {
    return (x - x) == Real(0) && (y - y) == Real(0) && (z - z) == Real(0);
}

// Per-thread scratch of a pass, reused (no allocation once warmed up): the culled snapshot, the
// flow at the block's nodes, the joints' targets there (and the drag slopes, Dynamic), and zeros
// standing for host forces when there are none.
template <class Real>
struct PassScratch {
    SnapshotData culled;
    LaneArray<Real> flow, bend, noForce;
};
template <class Real>
PassScratch<Real>& passScratch() {
    thread_local PassScratch<Real> scratch;
    return scratch;
}

// ---- joint-update policies: how a joint moves towards its target, one per solver mode -------
//
// A policy gives the target of a joint from the bend eq. 10 asks for (`target`), and the joint's
// new direction from its target (`move`, unnormalised, with its squared norm). A new solver mode
// is a new policy and a line in policyFor below.

template <SolverMode kMode, class Real>
struct JointPolicy;

/// Paper: the target is the unit direction cos(a) (r + T); the joint takes a relaxed step
/// towards it, at most maxJointTurn per pass.
template <class Real>
struct JointPolicy<SolverMode::Paper, Real> {
    static constexpr bool kUsesDragSlope = false;
    static constexpr int kLanes = kLanesOf<Real>;
    Real relaxation, maxTurnChord;
    // Per lane of the block: the fiber's fraction of both (#adaptive-relaxation), read once.
    Real rate[kLanes], turnChord[kLanes];

    explicit JointPolicy(const SolverConstants& constants)
        : relaxation(static_cast<Real>(constants.relaxation)),
          maxTurnChord(static_cast<Real>(constants.maxTurnChord)) {}

    template <class Pass>
    void prepare(const Pass& pass) {
        const Real* scale = &pass.state.relaxationScale[pass.laneBase];
        ANEMONE_LANES {
            rate[l] = relaxation * scale[l];
            turnChord[l] = maxTurnChord * scale[l];
        }
    }

    // With no direction to bend in (bends false), r itself.
    static void target(Real tangent, bool bends, Real toward, Real rx, Real ry, Real rz, Real bx,
                       Real by, Real bz, Real& tx, Real& ty, Real& tz) {
        const Real unit = bends ? Real(1) / std::sqrt(Real(1) + tangent * tangent) : Real(1);
        tx = unit * (rx + toward * bx);
        ty = unit * (ry + toward * by);
        tz = unit * (rz + toward * bz);
    }

    // The relaxed update (#relaxation) between unit directions; both lie within 90 degrees of r,
    // so the blend never vanishes. A fiber that has flipped takes only its fraction of the step
    // and of the turn limit (#adaptive-relaxation); at 1 the products are the settings'
    // themselves, bit for bit.
    template <class Pass>
    void move(Pass& pass, std::size_t slot, std::size_t /*modelSlot*/, std::size_t k, int l,
              Real /*attached*/, Real& ex, Real& ey, Real& ez, Real& e2) {
        FiberStateT<Real>& state = pass.state;
        const Real toX = pass.targetX[k], toY = pass.targetY[k], toZ = pass.targetZ[k];
        const Real oldX = state.localX[slot + l], oldY = state.localY[slot + l],
                   oldZ = state.localZ[slot + l];
        const Real stepX = rate[l] * (toX - oldX), stepY = rate[l] * (toY - oldY),
                   stepZ = rate[l] * (toZ - oldZ);
        // A joint turns at most maxTurn per pass (the chord of that angle): under a saturating
        // load every joint would otherwise jump towards 90 degrees at once and the chain curl up
        // into a folded fixed point. Only the direction is kept, so old + (maxTurnChord / chord)
        // step is taken as chord old + maxTurnChord step.
        const Real chord2 = stepX * stepX + stepY * stepY + stepZ * stepZ;
        const bool limited = chord2 > turnChord[l] * turnChord[l];
        const Real oldScale = limited ? std::sqrt(chord2) : Real(1);
        const Real stepScale = limited ? turnChord[l] : Real(1);
        ex = oldScale * oldX + stepScale * stepX;
        ey = oldScale * oldY + stepScale * stepY;
        ez = oldScale * oldZ + stepScale * stepZ;
        // A joint a contact turned past 90 degrees comes back through a blend that could vanish;
        // it then restarts from the target.
        const Real blend2 = ex * ex + ey * ey + ez * ez;
        const bool vanishes = !(blend2 > Real(1e-12) * oldScale * oldScale);
        ex = vanishes ? toX : ex;
        ey = vanishes ? toY : ey;
        ez = vanishes ? toZ : ez;
        e2 = vanishes ? toX * toX + toY * toY + toZ * toZ : blend2;
    }
};

/// Dynamic: the target is the spring elongation T; the joint is a damped spring carrying the
/// mass and drag slope of the attached nodes above it (summed top down), integrated by backward
/// Euler.
template <class Real>
struct JointPolicy<SolverMode::Dynamic, Real> {
    static constexpr bool kUsesDragSlope = true;
    static constexpr int kLanes = kLanesOf<Real>;
    Real structuralDamping;
    Real massAbove[kLanes] = {}, slopeAbove[kLanes] = {};

    explicit JointPolicy(const SolverConstants& constants)
        : structuralDamping(static_cast<Real>(
              SolverSettings::kStructuralDampingRange.clamp(constants.solver->structuralDamping))) {
    }

    template <class Pass>
    void prepare(const Pass& /*pass*/) {}

    static void target(Real /*tangent*/, bool /*bends*/, Real toward, Real /*rx*/, Real /*ry*/,
                       Real /*rz*/, Real bx, Real by, Real bz, Real& tx, Real& ty, Real& tz) {
        tx = toward * bx;
        ty = toward * by;
        tz = toward * bz;
    }

    // Backward Euler on m T'' = k (T_t - T) - c T': with w2 = k / m and g = c / m,
    // T'_new = (T' + h w2 (T_t - T)) / (1 + h g + h^2 w2).
    template <class Pass>
    void move(Pass& pass, std::size_t slot, std::size_t modelSlot, std::size_t k, int l,
              Real attached, Real& ex, Real& ey, Real& ez, Real& e2) {
        const FiberModelT<Real>& model = pass.model;
        FiberStateT<Real>& state = pass.state;
        const std::size_t o = slot + static_cast<std::size_t>(l);
        const std::size_t mo = modelSlot + static_cast<std::size_t>(l);
        const Real h = pass.passDuration;
        const Real length = model.length[mo];
        massAbove[l] += attached * model.nodeMass[mo];
        slopeAbove[l] += pass.dragSlope[k];
        const Real w2 = Real(1) / (model.bendCompliance[mo] * length * massAbove[l]);
        const Real gamma =
            slopeAbove[l] / massAbove[l] + Real(2) * structuralDamping * std::sqrt(w2);
        const Real denominator = Real(1) + h * gamma + h * h * w2;
        Real jx = state.tanX[o], jy = state.tanY[o], jz = state.tanZ[o];
        const Real vx = (state.rateX[o] + h * w2 * (pass.targetX[k] - jx)) / denominator;
        const Real vy = (state.rateY[o] + h * w2 * (pass.targetY[k] - jy)) / denominator;
        const Real vz = (state.rateZ[o] + h * w2 * (pass.targetZ[k] - jz)) / denominator;
        jx += h * vx;
        jy += h * vy;
        jz += h * vz;
        // Keep T across r, and under the ceiling.
        const Real rx = model.restX[mo], ry = model.restY[mo], rz = model.restZ[mo];
        const Real jr = jx * rx + jy * ry + jz * rz;
        jx -= jr * rx;
        jy -= jr * ry;
        jz -= jr * rz;
        const Real jNorm = std::sqrt(jx * jx + jy * jy + jz * jz);
        pass.clamps[l] += jNorm > kMaxTangent<Real> ? 1u : 0u;
        const Real shrink = jNorm > kMaxTangent<Real> ? kMaxTangent<Real> / jNorm : Real(1);
        jx *= shrink;
        jy *= shrink;
        jz *= shrink;
        // A detached joint keeps its state.
        state.tanX[o] = attached > Real(0) ? jx : state.tanX[o];
        state.tanY[o] = attached > Real(0) ? jy : state.tanY[o];
        state.tanZ[o] = attached > Real(0) ? jz : state.tanZ[o];
        state.rateX[o] = attached > Real(0) ? vx : state.rateX[o];
        state.rateY[o] = attached > Real(0) ? vy : state.rateY[o];
        state.rateZ[o] = attached > Real(0) ? vz : state.rateZ[o];
        ex = rx + jx;
        ey = ry + jy;
        ez = rz + jz;
        e2 = ex * ex + ey * ey + ez * ez;
    }
};

// ---- the pass over one block --------------------------------------------------------------
//
// Indexing: a node's row of a block is kLanes consecutive entries. `slot` is the first entry of
// node i's row in the state (block.base + i kLanes), `modelSlot` the same in the model
// (block.modelBase + i kLanes), and `k` an entry of the pass's scratch arrays (i kLanes + lane).

// kBreaking: some fiber of the world has a finite breaking force. Without, every node stays
// attached and the pass skips the breaking test and the drift of detached pieces.
template <DragModel kDrag, SolverMode kMode, bool kBreaking, class Real>
struct BlockPass {
    static constexpr int kLanes = kLanesOf<Real>;
    using Joints = JointPolicy<kMode, Real>;

    const FiberBlockT<kLanes>& block;
    const FiberModelT<Real>& model;
    FiberStateT<Real>& state;
    const SnapshotData& field;
    const SolverConstants& constants;
    const int nodeCount;
    const std::size_t laneBase;    // the block's first entry in the per-lane arrays
    const std::size_t blockSlots;  // entries per array of the block: nodeCount * kLanes
    const Real passDuration;       // s
    const Real gravityX, gravityY, gravityZ;
    const Real reynoldsPerSpeedRadius;
    const bool normalDrag;      // docs/validation.md#drag-direction
    const Real skinFriction;    // normal drag: along the segment, on the drag area
    const int* const brokenAt;  // per lane of the block
    PassScratch<Real>& scratch;

    // Carried from stage to stage, per lane.
    // Where the root was when the nodes were last rebuilt (the field is sampled there), and how
    // far an anchored root has moved since.
    Real originX[kLanes], originY[kLanes], originZ[kLanes];
    Real rootShiftX[kLanes] = {}, rootShiftY[kLanes] = {}, rootShiftZ[kLanes] = {};
    // F_L(N_{i+1}) and F_M(N_i) on their way down the chain; after it, what reaches the root.
    Real carryLX[kLanes], carryLY[kLanes], carryLZ[kLanes];
    Real carryMX[kLanes], carryMY[kLanes], carryMZ[kLanes];
    int breakCandidate[kLanes];  // the lowest node over the breaking threshold, or brokenAt
    unsigned clamps[kLanes] = {}, guards[kLanes];

    // Per node of the block (scratch, indexed by k).
    Real *velocityX = nullptr, *velocityY = nullptr, *velocityZ = nullptr;        // V(N_i), m/s
    const Real *externalX = nullptr, *externalY = nullptr, *externalZ = nullptr;  // host, N
    Real *acrossX = nullptr, *acrossY = nullptr, *acrossZ = nullptr;              // F_T / |F_T|
    Real* acrossNorm = nullptr;                                                   // |F_T|, N
    // The joint's target (JointPolicy::target) and, Dynamic, the drag slope.
    Real *targetX = nullptr, *targetY = nullptr, *targetZ = nullptr;
    Real* dragSlope = nullptr;
    const bool beam;  // the beam bending law (docs/validation.md), else the paper's

    BlockPass(const FiberBlockT<kLanes>& theBlock, const FiberModelT<Real>& theModel,
              FiberStateT<Real>& theState, const SnapshotData& theField, double duration,
              const SolverConstants& theConstants)
        : block(theBlock),
          model(theModel),
          state(theState),
          field(theField),
          constants(theConstants),
          nodeCount(theBlock.nodeCount),
          laneBase(theBlock.laneBase),
          blockSlots(static_cast<std::size_t>(theBlock.nodeCount) * kLanes),
          passDuration(static_cast<Real>(duration)),
          gravityX(static_cast<Real>(theConstants.fluid->gravity.x)),
          gravityY(static_cast<Real>(theConstants.fluid->gravity.y)),
          gravityZ(static_cast<Real>(theConstants.fluid->gravity.z)),
          reynoldsPerSpeedRadius(static_cast<Real>(theConstants.reynoldsPerSpeedRadius)),
          normalDrag(theConstants.normalDrag),
          skinFriction(static_cast<Real>(theConstants.skinFriction)),
          brokenAt(&theState.brokenAt[theBlock.laneBase]),
          scratch(passScratch<Real>()),
          beam(theConstants.bending == BendingLaw::Beam) {}

    [[nodiscard]] std::size_t slotOf(int node) const {
        return block.base + static_cast<std::size_t>(node) * kLanes;
    }
    [[nodiscard]] std::size_t modelSlotOf(int node) const {
        return block.modelBase + static_cast<std::size_t>(node) * kLanes;
    }
    [[nodiscard]] Real attachedAt(int node, int l) const {
        return (!kBreaking || node < brokenAt[l]) ? Real(1) : Real(0);
    }

    void run() {
        rideOnParents();
        sampleFlow();
        readHostForces();
        sumForcesDownTheChain();
        // Dynamic under the beam law, moveBeamJoints takes its targets from the moments itself.
        if (!(kMode == SolverMode::Dynamic && beam)) findJointTargets();
        moveJoints();
        collectRootForces();
        rebuildFromTheRoot();
        if (constants.obstacles != nullptr && !constants.obstacles->empty())
            resolveContacts<kMode>(block, model, state, *constants.obstacles);
    }

    // 0. Anchored roots ride on their parent node, turned by its frame (#anchoring). The nodes
    // are still where the last rebuild put them, relative to the root as it was then: the field
    // is sampled there (`origin`), and a detached piece keeps its world position by moving back
    // as much as its root moved.
    void rideOnParents() {
        FiberStateT<Real>& s = state;
        const std::size_t lb = laneBase;
        ANEMONE_LANES {
            originX[l] = s.rootX[lb + l];
            originY[l] = s.rootY[lb + l];
            originZ[l] = s.rootZ[lb + l];
        }
        const std::size_t rootModel = block.modelBase;
        for (int l = 0; l < kLanes; ++l) {
            const std::int64_t parent = model.anchorSlot[lb + l];
            if (parent < 0) continue;
            const auto p = static_cast<std::size_t>(parent);
            const auto parentLane = static_cast<std::size_t>(model.anchorLane[lb + l]);
            const Real qw = s.frameW[p], qx = s.frameX[p], qy = s.frameY[p], qz = s.frameZ[p];
            Real ox, oy, oz, ax, ay, az;
            rotate(qw, qx, qy, qz, model.anchorOffsetX[lb + l], model.anchorOffsetY[lb + l],
                   model.anchorOffsetZ[lb + l], ox, oy, oz);
            rotate(qw, qx, qy, qz, model.restX[rootModel + l], model.restY[rootModel + l],
                   model.restZ[rootModel + l], ax, ay, az);
            const Real x = s.rootX[parentLane] + s.posX[p] + ox;
            const Real y = s.rootY[parentLane] + s.posY[p] + oy;
            const Real z = s.rootZ[parentLane] + s.posZ[p] + oz;
            rootShiftX[l] = x - s.rootX[lb + l];
            rootShiftY[l] = y - s.rootY[lb + l];
            rootShiftZ[l] = z - s.rootZ[lb + l];
            s.rootX[lb + l] = x;
            s.rootY[lb + l] = y;
            s.rootZ[lb + l] = z;
            s.rootQw[lb + l] = qw;
            s.rootQx[lb + l] = qx;
            s.rootQy[lb + l] = qy;
            s.rootQz[lb + l] = qz;
            s.rootAxisX[lb + l] = ax;
            s.rootAxisY[lb + l] = ay;
            s.rootAxisZ[lb + l] = az;
        }
    }

    // 1. The field at every node (eq. 1); with culling, only the singularities that reach the
    // block's bounds, windowed. The flow lives only through this pass: a scratch of the
    // thread's, so the step streams no velocity arrays through memory.
    void sampleFlow() {
        const SnapshotData* sampled = &field;
        if (constants.cull != nullptr) {
            Vec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
            for (int i = 0; i < nodeCount; ++i) {
                const std::size_t slot = slotOf(i);
                for (int l = 0; l < kLanes; ++l) {
                    const Vec3 p{originX[l] + state.posX[slot + l],
                                 originY[l] + state.posY[slot + l],
                                 originZ[l] + state.posZ[slot + l]};
                    lo = glm::min(lo, p);
                    hi = glm::max(hi, p);
                }
            }
            constants.cull->select(field, lo, hi, scratch.culled);
            sampled = &scratch.culled;
        }
        LaneArray<Real>& flow = scratch.flow;
        if (flow.size() < 3 * blockSlots) flow.resize(3 * blockSlots);
        velocityX = flow.data();
        velocityY = velocityX + blockSlots;
        velocityZ = velocityY + blockSlots;
        // Several nodes a call (8, 4, 2, 1: any count in at most log2 + 1 calls): each
        // singularity's constants are then read once for up to 128 points.
        int first = 0;
        for (; first + 8 <= nodeCount; first += 8) sampleNodes<8>(*sampled, first);
        if (first + 4 <= nodeCount) {
            sampleNodes<4>(*sampled, first);
            first += 4;
        }
        if (first + 2 <= nodeCount) {
            sampleNodes<2>(*sampled, first);
            first += 2;
        }
        if (first < nodeCount) sampleNodes<1>(*sampled, first);
    }

    template <int kNodes>
    void sampleNodes(const SnapshotData& sampled, int first) {
        constexpr int kPoints = kNodes * kLanes;
        const std::size_t k = static_cast<std::size_t>(first) * kLanes;
        Real atX[kPoints], atY[kPoints], atZ[kPoints];  // world positions
        for (int j = 0; j < kNodes; ++j) {
            const std::size_t slot = slotOf(first + j);
            Real* const x = atX + j * kLanes;
            Real* const y = atY + j * kLanes;
            Real* const z = atZ + j * kLanes;
            ANEMONE_LANES {
                x[l] = originX[l] + state.posX[slot + l];
                y[l] = originY[l] + state.posY[slot + l];
                z[l] = originZ[l] + state.posZ[slot + l];
            }
        }
        sampleLanes<kPoints>(sampled, atX, atY, atZ, velocityX + k, velocityY + k, velocityZ + k);
    }

    // Host forces: read only when the world has any (almost never), else zeros from the scratch.
    void readHostForces() {
        if (constants.externalForces) {
            externalX = &state.externalX[block.base];
            externalY = &state.externalY[block.base];
            externalZ = &state.externalZ[block.base];
            return;
        }
        LaneArray<Real>& zeros = scratch.noForce;  // never written: stays zeros
        if (zeros.size() < blockSlots) zeros.resize(blockSlots, Real(0));
        externalX = externalY = externalZ = zeros.data();
    }

    // 2. The top-to-root force pass, in three stages. The chain follows the nodes: a node's net
    // force needs the forces the node above passes down (F_L and F_M, eq. 12-13), and it does
    // nothing else but keep F_T. The targets and the joints, which nothing else in the pass
    // reads, come after: their iterations are independent, so the processor overlaps them instead
    // of waiting, node after node, on one long chain of roots and divisions (decision 0008).
    void sumForcesDownTheChain() {
        LaneArray<Real>& bend = scratch.bend;
        const std::size_t rows = Joints::kUsesDragSlope ? 8 : 7;  // the arrays below that are used
        if (bend.size() < rows * blockSlots) bend.resize(rows * blockSlots);
        acrossX = bend.data();
        acrossY = acrossX + blockSlots;
        acrossZ = acrossY + blockSlots;
        acrossNorm = acrossZ + blockSlots;
        targetX = acrossNorm + blockSlots;
        targetY = targetX + blockSlots;
        targetZ = targetY + blockSlots;
        dragSlope = targetZ + blockSlots;
        // The net forces are almost always finite: the chain runs without the guard on its
        // critical path, and once more with it where some force was not.
        runChain<false>();
        unsigned nonFinite = 0;
        ANEMONE_LANES nonFinite += guards[l];
        if (nonFinite != 0) runChain<true>();
    }

    // The chain of the bending law, with the drag's direction fixed for the whole loop.
    template <bool kGuard>
    void runChain() {
        if (beam) {
            normalDrag ? beamChain<kGuard, true>() : beamChain<kGuard, false>();
        } else {
            normalDrag ? chain<kGuard, true>() : chain<kGuard, false>();
        }
    }

    // The loads on node i, N: drag (eq. 9 or 6-8) given the direction d of the segment the node
    // stands for, weight less buoyancy, the host's force; and the drag's slope.
    template <bool kNormal>
    void nodeLoad(std::size_t mo, std::size_t k, Real dx, Real dy, Real dz, Real& fx, Real& fy,
                  Real& fz, Real& slope) const {
        const FiberModelT<Real>& m = model;
        directedDrag<kDrag, kNormal>(skinFriction, reynoldsPerSpeedRadius, m.dragArea[mo],
                                     m.radius[mo], velocityX[k], velocityY[k], velocityZ[k], dx, dy,
                                     dz, fx, fy, fz, slope);
        const Real weight = m.buoyantMass[mo];
        fx = fx + weight * gravityX + externalX[k];
        fy = fy + weight * gravityY + externalY[k];
        fz = fz + weight * gravityZ + externalZ[k];
    }

    // The force carried to node i breaks a whole fiber above a threshold (section 4.3); going
    // down, the lowest node over the threshold wins. A fiber breaks once: the stump stays.
    void noteBreak(int l, int i, Real fx, Real fy, Real fz) {
        if constexpr (kBreaking) {
            const Real force2 = fx * fx + fy * fy + fz * fz;
            const Real threshold2 = model.breakingForceSquared[laneBase + std::size_t(l)];
            breakCandidate[l] =
                ((brokenAt[l] == nodeCount) & (force2 > threshold2)) ? i : breakCandidate[l];
        }
    }

    // The beam law's force pass (docs/validation.md): going down, S_i = the loads on nodes i..top
    // and the bending moment about node i-1, M_i = M_{i+1} + (N_i - N_{i-1}) x S_i, which is
    // sum_{j >= i} (N_j - N_{i-1}) x F_j with every lever arm. A joint bends by M_i (its unit
    // vector and norm go to `across`); S_i is the force carried to node i (breaking) and, at the
    // end, to the root. Dynamic: the drag slopes, for moveBeamJoints.
    template <bool kGuard, bool kNormal>
    void beamChain() {
        FiberStateT<Real>& s = state;
        const int n = nodeCount;
        Real sumX[kLanes], sumY[kLanes], sumZ[kLanes], momentX[kLanes], momentY[kLanes],
            momentZ[kLanes], aboveX[kLanes], aboveY[kLanes], aboveZ[kLanes];
        ANEMONE_LANES {
            sumX[l] = sumY[l] = sumZ[l] = momentX[l] = momentY[l] = momentZ[l] = Real(0);
            aboveX[l] = aboveY[l] = aboveZ[l] = Real(0);
            breakCandidate[l] = brokenAt[l];
            guards[l] = 0u;
        }
        for (int i = n - 1; i >= 1; --i) {
            const std::size_t slot = slotOf(i);
            const std::size_t parentSlot = slot - kLanes;  // node i-1
            const std::size_t modelSlot = modelSlotOf(i);
            ANEMONE_LANES {
                const Real attached = attachedAt(i, l);
                const std::size_t o = slot + static_cast<std::size_t>(l);
                const std::size_t mo = modelSlot + static_cast<std::size_t>(l);
                const std::size_t k = o - block.base;
                // The lever of segment i, N_{i-1}N_i.
                const Real lx = s.posX[o] - s.posX[parentSlot + l];
                const Real ly = s.posY[o] - s.posY[parentSlot + l];
                const Real lz = s.posZ[o] - s.posZ[parentSlot + l];
                // The node stands for half of each segment beside it (the trapezoidal lumping):
                // its drag's direction is their bisector (segment i's alone at the tip). Only the
                // normal drag reads it.
                Real ux = Real(0), uy = Real(0), uz = Real(0);
                if constexpr (kNormal) {
                    const Real inverseLength = model.inverseLength[mo];
                    const Real dx = lx * inverseLength, dy = ly * inverseLength,
                               dz = lz * inverseLength;
                    const Real bx = dx + aboveX[l], by = dy + aboveY[l], bz = dz + aboveZ[l];
                    const Real b2 = bx * bx + by * by + bz * bz;
                    const Real inverseB = b2 > Real(1e-12) ? Real(1) / std::sqrt(b2) : Real(0);
                    const bool top = i == n - 1;
                    ux = top ? dx : bx * inverseB;
                    uy = top ? dy : by * inverseB;
                    uz = top ? dz : bz * inverseB;
                    aboveX[l] = dx;
                    aboveY[l] = dy;
                    aboveZ[l] = dz;
                }
                Real fx, fy, fz, slope;
                nodeLoad<kNormal>(mo, k, ux, uy, uz, fx, fy, fz, slope);
                fx = attached * fx + sumX[l];
                fy = attached * fy + sumY[l];
                fz = attached * fz + sumZ[l];
                Real mx = momentX[l] + (ly * fz - lz * fy);
                Real my = momentY[l] + (lz * fx - lx * fz);
                Real mz = momentZ[l] + (lx * fy - ly * fx);
                const bool finite =
                    (int(finite3(fx, fy, fz)) & int(finite3(mx, my, mz))) != 0;  // no branch
                guards[l] += finite ? 0u : 1u;
                if constexpr (kGuard) {
                    fx = finite ? fx : Real(0);
                    fy = finite ? fy : Real(0);
                    fz = finite ? fz : Real(0);
                    mx = finite ? mx : Real(0);
                    my = finite ? my : Real(0);
                    mz = finite ? mz : Real(0);
                }
                noteBreak(l, i, fx, fy, fz);
                sumX[l] = fx;
                sumY[l] = fy;
                sumZ[l] = fz;
                momentX[l] = mx;
                momentY[l] = my;
                momentZ[l] = mz;
                const Real norm = std::sqrt(mx * mx + my * my + mz * mz);
                s.moment[o] = norm;
                const Real inverseNorm = norm >= kTiny<Real> ? Real(1) / norm : Real(0);
                acrossX[k] = mx * inverseNorm;
                acrossY[k] = my * inverseNorm;
                acrossZ[k] = mz * inverseNorm;
                acrossNorm[k] = norm;
                if constexpr (Joints::kUsesDragSlope) dragSlope[k] = attached * slope;
            }
        }
        ANEMONE_LANES {
            carryLX[l] = sumX[l];
            carryLY[l] = sumY[l];
            carryLZ[l] = sumZ[l];
            carryMX[l] = carryMY[l] = carryMZ[l] = Real(0);
        }
    }

    // kGuard: a net force that is not finite (a NaN or an infinity, which would otherwise reach
    // every node below) is replaced by zero, and counted. Without, it is only counted.
    template <bool kGuard, bool kNormal>
    void chain() {
        FiberStateT<Real>& s = state;
        const FiberModelT<Real>& m = model;
        const std::size_t lb = laneBase;
        const int n = nodeCount;
        ANEMONE_LANES {
            carryLX[l] = carryLY[l] = carryLZ[l] = carryMX[l] = carryMY[l] = carryMZ[l] = Real(0);
            breakCandidate[l] = brokenAt[l];
            guards[l] = 0u;
        }
        // The current segment direction d = N_{i-1}N_i / L_i: at node i it is the parent
        // direction found at node i+1, so each is computed once.
        Real dirX[kLanes], dirY[kLanes], dirZ[kLanes];
        if (n >= 2) {
            const std::size_t top = slotOf(n - 1), topModel = modelSlotOf(n - 1);
            ANEMONE_LANES {
                dirX[l] =
                    (s.posX[top + l] - s.posX[top - kLanes + l]) * m.inverseLength[topModel + l];
                dirY[l] =
                    (s.posY[top + l] - s.posY[top - kLanes + l]) * m.inverseLength[topModel + l];
                dirZ[l] =
                    (s.posZ[top + l] - s.posZ[top - kLanes + l]) * m.inverseLength[topModel + l];
            }
        }
        for (int i = n - 1; i >= 1; --i) {
            const std::size_t slot = slotOf(i);
            const std::size_t parentSlot = slot - kLanes;  // node i-1
            const std::size_t modelSlot = modelSlotOf(i), parentModelSlot = modelSlot - kLanes;
            // Direction of segment i-1, N_{i-2}N_{i-1} / L_{i-1}; the root's virtual segment is
            // its rest axis, with L_1 stored at the root (#root-segment).
            Real parentX[kLanes], parentY[kLanes], parentZ[kLanes];
            if (i == 1) {
                ANEMONE_LANES {
                    parentX[l] = s.rootAxisX[lb + l];
                    parentY[l] = s.rootAxisY[lb + l];
                    parentZ[l] = s.rootAxisZ[lb + l];
                }
            } else {
                const std::size_t grandparentSlot = parentSlot - kLanes;  // node i-2
                ANEMONE_LANES {
                    const Real inverseLength = m.inverseLength[parentModelSlot + l];
                    parentX[l] =
                        (s.posX[parentSlot + l] - s.posX[grandparentSlot + l]) * inverseLength;
                    parentY[l] =
                        (s.posY[parentSlot + l] - s.posY[grandparentSlot + l]) * inverseLength;
                    parentZ[l] =
                        (s.posZ[parentSlot + l] - s.posZ[grandparentSlot + l]) * inverseLength;
                }
            }
            ANEMONE_LANES {
                const Real attached = attachedAt(i, l);
                const std::size_t o = slot + static_cast<std::size_t>(l);
                const std::size_t mo = modelSlot + static_cast<std::size_t>(l);
                const std::size_t k = o - block.base;
                // Net force (eq. 13).
                Real fx, fy, fz, slope;
                nodeLoad<kNormal>(mo, k, dirX[l], dirY[l], dirZ[l], fx, fy, fz, slope);
                if constexpr (Joints::kUsesDragSlope) dragSlope[k] = attached * slope;
                fx = attached * fx + carryLX[l] + carryMX[l];
                fy = attached * fy + carryLY[l] + carryMY[l];
                fz = attached * fz + carryLZ[l] + carryMZ[l];
                const bool finite = finite3(fx, fy, fz);
                guards[l] += finite ? 0u : 1u;
                if constexpr (kGuard) {
                    fx = finite ? fx : Real(0);
                    fy = finite ? fy : Real(0);
                    fz = finite ? fz : Real(0);
                }
                noteBreak(l, i, fx, fy, fz);

                // F = F_L + F_T, F_L passed down as the same world vector (#axial-force).
                const Real dx = dirX[l], dy = dirY[l], dz = dirZ[l];
                const Real along = fx * dx + fy * dy + fz * dz;
                const Real tx = fx - along * dx, ty = fy - along * dy, tz = fz - along * dz;
                const Real transverse = std::sqrt(tx * tx + ty * ty + tz * tz);
                carryLX[l] = along * dx;
                carryLY[l] = along * dy;
                carryLZ[l] = along * dz;

                // The force the moment M = L (d x F_T) (#moment-vector) transmits, eq. 12:
                // |M| / L_{i-1} * unit(N_{i-1}N_{i-2} x M), N_{i-1}N_{i-2} = -p. Since F_T = F -
                // (F.d) d, -p x (d x F_T) = (p.d) F - (p.F) d =: c, straight from F, and |M| = L
                // |F_T|, so the force is (L / L_{i-1}) (|F_T| / |c|) c. (Not sqrt(|F_T|^2 /
                // |c|^2): that overflows for a nearly vanishing c.)
                const Real length = m.length[mo];
                const Real px = parentX[l], py = parentY[l], pz = parentZ[l];
                const Real pd = px * dx + py * dy + pz * dz, pf = px * fx + py * fy + pz * fz;
                const Real cx = pd * fx - pf * dx, cy = pd * fy - pf * dy, cz = pd * fz - pf * dz;
                const Real c2 = cx * cx + cy * cy + cz * cz;
                const Real ratio = c2 > Real(0) ? transverse / std::sqrt(c2) : Real(0);
                const Real scaleM = length * m.inverseLength[parentModelSlot + l] * ratio;
                carryMX[l] = scaleM * cx;
                carryMY[l] = scaleM * cy;
                carryMZ[l] = scaleM * cz;
                dirX[l] = px;  // node i-1's segment direction
                dirY[l] = py;
                dirZ[l] = pz;
                s.moment[o] = length * transverse;  // |M(N_i)|
                // F_T for the targets, as |F_T| and a unit vector, so that the bend's direction
                // is found at any scale of force (a 1e-21 N force on a fiber 1e38 times as soft).
                const Real inverseTransverse =
                    transverse >= kTiny<Real> ? Real(1) / transverse : Real(0);
                acrossX[k] = tx * inverseTransverse;
                acrossY[k] = ty * inverseTransverse;
                acrossZ[k] = tz * inverseTransverse;
                acrossNorm[k] = transverse;
            }
        }
    }

    // The joints' targets: independent from node to node.
    void findJointTargets() {
        const FiberStateT<Real>& s = state;
        const FiberModelT<Real>& m = model;
        for (int i = nodeCount - 1; i >= 1; --i) {
            const std::size_t slot = slotOf(i);
            const std::size_t parentSlot = slot - kLanes;  // node i-1
            const std::size_t modelSlot = modelSlotOf(i);
            ANEMONE_LANES {
                const std::size_t k = slot - block.base + static_cast<std::size_t>(l);
                const std::size_t parent = parentSlot + static_cast<std::size_t>(l);
                const std::size_t mo = modelSlot + static_cast<std::size_t>(l);
                // F_T's (Beam: M's) direction in the parent's frame (inverse rotation by
                // G_{i-1}).
                Real gx, gy, gz;
                rotate(s.frameW[parent], -s.frameX[parent], -s.frameY[parent], -s.frameZ[parent],
                       acrossX[k], acrossY[k], acrossZ[k], gx, gy, gz);
                const Real rx = m.restX[mo], ry = m.restY[mo], rz = m.restZ[mo];
                Real bx, by, bz, tangent;
                if (beam) {
                    // The joint turns r about M by a = |M across r| l / (E I): towards M x r.
                    bx = gy * rz - gz * ry;
                    by = gz * rx - gx * rz;
                    bz = gx * ry - gy * rx;
                    const Real angle = acrossNorm[k] * m.bendCompliance[mo] *
                                       std::sqrt(bx * bx + by * by + bz * bz);
                    clamps[l] += angle > kMaxBeamAngle<Real> ? 1u : 0u;
                    tangent = tangentBelowQuarterTurn(std::min(angle, kMaxBeamAngle<Real>));
                } else {
                    // Bending, eq. 10: tan a = |F_T| / (k L), towards F_T's unit part across r
                    // (#bend-direction).
                    const Real rawTangent = acrossNorm[k] * m.bendCompliance[mo];
                    clamps[l] += rawTangent > kMaxTangent<Real> ? 1u : 0u;
                    tangent = std::min(rawTangent, kMaxTangent<Real>);
                    const Real gr = gx * rx + gy * ry + gz * rz;
                    bx = gx - gr * rx;
                    by = gy - gr * ry;
                    bz = gz - gr * rz;
                }
                // T_target = tan a * the unit bend direction b / |b|. Within 1e-20 rad of r, the
                // load has no direction across it (and tan a / |b| would overflow).
                const Real bNorm = std::sqrt(bx * bx + by * by + bz * bz);
                const bool bends = bNorm > Real(1e-20);
                const Real toward = bends ? tangent / bNorm : Real(0);
                Joints::target(tangent, bends, toward, rx, ry, rz, bx, by, bz, targetX[k],
                               targetY[k], targetZ[k]);
            }
        }
    }

    // The joints move towards their targets (the mode's policy), top down; Dynamic under the beam
    // law, by its implicit step instead.
    void moveJoints() {
        if constexpr (kMode == SolverMode::Dynamic) {
            if (beam) return moveBeamJoints();
        }
        FiberStateT<Real>& s = state;
        Joints joints(constants);
        joints.prepare(*this);
        for (int i = nodeCount - 1; i >= 1; --i) {
            const std::size_t slot = slotOf(i);
            const std::size_t modelSlot = modelSlotOf(i);
            ANEMONE_LANES {
                const Real attached = attachedAt(i, l);
                const std::size_t k = slot - block.base + static_cast<std::size_t>(l);
                Real ex, ey, ez, e2;
                joints.move(*this, slot, modelSlot, k, l, attached, ex, ey, ez, e2);
                const Real invE = Real(1) / std::sqrt(e2);
                s.localX[slot + l] = attached > Real(0) ? ex * invE : s.localX[slot + l];
                s.localY[slot + l] = attached > Real(0) ? ey * invE : s.localY[slot + l];
                s.localZ[slot + l] = attached > Real(0) ? ez * invE : s.localZ[slot + l];
            }
        }
    }

    // Dynamic under the beam law: one implicit step of the joints' equations of motion
    // (beam_dynamics.hpp), fiber by fiber, in double. Only the attached joints move; a joint the
    // step cannot solve for (a non-finite load) keeps its state and is counted as a guard.
    void moveBeamJoints() {
        FiberStateT<Real>& s = state;
        const FiberModelT<Real>& m = model;
        thread_local BeamScratch beamScratch;
        thread_local std::vector<BeamJoint> joints;
        thread_local std::vector<BeamNode> nodes;
        const double damping =
            SolverSettings::kStructuralDampingRange.clamp(constants.solver->structuralDamping);
        for (int l = 0; l < block.activeLanes; ++l) {
            const int count = (kBreaking ? std::min(brokenAt[l], nodeCount) : nodeCount) - 1;
            if (count < 1) continue;
            joints.resize(std::size_t(count));
            nodes.resize(std::size_t(count));
            for (int i = 1; i <= count; ++i) {
                const std::size_t o = slotOf(i) + std::size_t(l),
                                  mo = modelSlotOf(i) + std::size_t(l);
                const std::size_t parent = o - kLanes, k = o - block.base;
                const Rotation<double> frame{s.frameW[parent], s.frameX[parent], s.frameY[parent],
                                             s.frameZ[parent]};
                const Vec3 r{m.restX[mo], m.restY[mo], m.restZ[mo]};
                const auto [u, v] = acrossAxes(r);
                BeamJoint& joint = joints[std::size_t(i - 1)];
                joint.pivot = {s.posX[parent], s.posY[parent], s.posZ[parent]};
                joint.axisU = rotated(frame, u);
                joint.axisV = rotated(frame, v);
                const double compliance = m.bendCompliance[mo];
                joint.stiffness = 1.0 / compliance;
                const Vec3 moment =
                    double(acrossNorm[k]) * Vec3{acrossX[k], acrossY[k], acrossZ[k]};
                const Vec3 momentInFrame = rotated(inverse(frame), moment);
                joint.targetU = compliance * glm::dot(momentInFrame, u);
                joint.targetV = compliance * glm::dot(momentInFrame, v);
                const Vec3 t{s.tanX[o], s.tanY[o], s.tanZ[o]};
                const double tangent = glm::length(t);
                const Vec3 axis = tangent > 0.0 ? glm::cross(r, t) / tangent : Vec3{0, 0, 0};
                const double turn = std::atan(tangent);
                joint.phiU = turn * glm::dot(axis, u);
                joint.phiV = turn * glm::dot(axis, v);
                const Vec3 rate{s.rateX[o], s.rateY[o], s.rateZ[o]};
                joint.rateU = glm::dot(rate, u);
                joint.rateV = glm::dot(rate, v);
                nodes[std::size_t(i - 1)] = {Vec3{s.posX[o], s.posY[o], s.posZ[o]},
                                             double(m.nodeMass[mo]), double(dragSlope[k])};
            }
            if (!stepBeamJoints(joints, nodes, passDuration, damping, beamScratch)) {
                ++guards[l];
                continue;
            }
            for (int i = 1; i <= count; ++i) {
                const std::size_t o = slotOf(i) + std::size_t(l),
                                  mo = modelSlotOf(i) + std::size_t(l);
                const BeamJoint& joint = joints[std::size_t(i - 1)];
                const Vec3 r{m.restX[mo], m.restY[mo], m.restZ[mo]};
                const auto [u, v] = acrossAxes(r);
                const Vec3 phi = joint.phiU * u + joint.phiV * v;  // in the parent's frame
                double turn = glm::length(phi);
                clamps[l] += turn > double(kMaxBeamAngle<Real>) ? 1u : 0u;
                const Vec3 axis = turn > 0.0 ? phi / turn : Vec3{0, 0, 0};
                turn = std::min(turn, double(kMaxBeamAngle<Real>));
                const Vec3 t = std::tan(turn) * glm::cross(axis, r);
                const Vec3 rate = joint.rateU * u + joint.rateV * v;
                const Vec3 e = glm::normalize(r + t);
                s.tanX[o] = Real(t.x);
                s.tanY[o] = Real(t.y);
                s.tanZ[o] = Real(t.z);
                s.rateX[o] = Real(rate.x);
                s.rateY[o] = Real(rate.y);
                s.rateZ[o] = Real(rate.z);
                s.localX[o] = Real(e.x);
                s.localY[o] = Real(e.y);
                s.localZ[o] = Real(e.z);
            }
        }
    }

    // Two unit axes across the unit r, fixed by r alone.
    static std::pair<Vec3, Vec3> acrossAxes(Vec3 r) {
        const Vec3 other = std::abs(r.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
        const Vec3 u = glm::normalize(glm::cross(r, other));
        return {u, glm::cross(r, u)};
    }
    static Vec3 rotated(Rotation<double> q, Vec3 v) {
        Vec3 out;
        rotate(q.w, q.x, q.y, q.z, v.x, v.y, v.z, out.x, out.y, out.z);
        return out;
    }
    static Rotation<double> inverse(Rotation<double> q) { return {q.w, -q.x, -q.y, -q.z}; }

    // The root: what the chain carries plus the drag and weight at the root itself
    // (#root-segment); then the lanes' counters and breaks go to the state.
    void collectRootForces() {
        normalDrag ? collectRootForcesWith<true>() : collectRootForcesWith<false>();
    }
    template <bool kNormal>
    void collectRootForcesWith() {
        FiberStateT<Real>& s = state;
        const FiberModelT<Real>& m = model;
        const std::size_t lb = laneBase, root = block.modelBase;
        ANEMONE_LANES {
            // The root stands for its virtual segment along its axis (#root-segment).
            Real fx, fy, fz, slope;
            directedDrag<kDrag, kNormal>(skinFriction, reynoldsPerSpeedRadius, m.dragArea[root + l],
                                         m.radius[root + l], velocityX[l], velocityY[l],
                                         velocityZ[l], s.rootAxisX[lb + l], s.rootAxisY[lb + l],
                                         s.rootAxisZ[lb + l], fx, fy, fz, slope);
            const Real weight = m.buoyantMass[root + l];
            fx += weight * gravityX + externalX[l] + carryLX[l] + carryMX[l];
            fy += weight * gravityY + externalY[l] + carryLY[l] + carryMY[l];
            fz += weight * gravityZ + externalZ[l] + carryLZ[l] + carryMZ[l];
            const bool finite = finite3(fx, fy, fz);
            guards[l] += finite ? 0u : 1u;
            s.rootForceX[lb + l] = finite ? fx : Real(0);
            s.rootForceY[lb + l] = finite ? fy : Real(0);
            s.rootForceZ[lb + l] = finite ? fz : Real(0);
            s.moment[block.base + l] = Real(0);
            if constexpr (kBreaking) {
                const Real force2 = finite ? fx * fx + fy * fy + fz * fz : Real(0);
                // Over the threshold at the root: everything above it detaches.
                const Real threshold2 = m.breakingForceSquared[lb + l];
                breakCandidate[l] =
                    ((brokenAt[l] == nodeCount) & (force2 > threshold2)) ? 1 : breakCandidate[l];
            }
        }
        for (int l = 0; l < kLanes; ++l) {
            s.clampHits[lb + l] += clamps[l];
            s.guardHits[lb + l] += guards[l];
            if (breakCandidate[l] < s.brokenAt[lb + l]) {
                s.brokenAt[lb + l] = breakCandidate[l];
                s.newBreak[lb + l] = breakCandidate[l];
            }
        }
    }

    // 3. Rebuild root to top, relative to the root (#joint-state). Detached nodes drift with
    // the flow at the break node's velocity.
    void rebuildFromTheRoot() {
        FiberStateT<Real>& s = state;
        const FiberModelT<Real>& m = model;
        const std::size_t lb = laneBase, base = block.base;
        const int n = nodeCount;
        const Real h = passDuration;
        Real frameW[kLanes], frameX[kLanes], frameY[kLanes], frameZ[kLanes];
        Real px[kLanes], py[kLanes], pz[kLanes];
        Real driftX[kLanes] = {}, driftY[kLanes] = {}, driftZ[kLanes] = {};
        for (int l = 0; l < (kBreaking ? kLanes : 0); ++l) {
            const std::size_t b =
                static_cast<std::size_t>(std::min(brokenAt[l], n - 1)) * kLanes + l;
            const Real x = h * velocityX[b], y = h * velocityY[b], z = h * velocityZ[b];
            const bool finite = finite3(x, y, z);
            driftX[l] = (finite ? x : Real(0)) - rootShiftX[l];
            driftY[l] = (finite ? y : Real(0)) - rootShiftY[l];
            driftZ[l] = (finite ? z : Real(0)) - rootShiftZ[l];
        }
        ANEMONE_LANES {
            frameW[l] = s.rootQw[lb + l];
            frameX[l] = s.rootQx[lb + l];
            frameY[l] = s.rootQy[lb + l];
            frameZ[l] = s.rootQz[lb + l];
            px[l] = s.posX[base + l] = Real(0);
            py[l] = s.posY[base + l] = Real(0);
            pz[l] = s.posZ[base + l] = Real(0);
            s.frameW[base + l] = frameW[l];
            s.frameX[base + l] = frameX[l];
            s.frameY[base + l] = frameY[l];
            s.frameZ[base + l] = frameZ[l];
        }
        // Paper: the tip as the last pass left it, for the flip test.
        Real oldTipX[kLanes], oldTipY[kLanes], oldTipZ[kLanes];
        if constexpr (kMode == SolverMode::Paper) {
            const std::size_t tip = slotOf(n - 1);
            ANEMONE_LANES {
                oldTipX[l] = s.posX[tip + l];
                oldTipY[l] = s.posY[tip + l];
                oldTipZ[l] = s.posZ[tip + l];
            }
        }
        // Every joint's turn first, independent from node to node (the force pass's scratch is
        // free again); the chain from the root then only composes and rotates.
        Real* const turnW = acrossX;
        Real* const turnX = turnW + blockSlots;
        Real* const turnY = turnX + blockSlots;
        Real* const turnZ = turnY + blockSlots;
        for (int i = 1; i < n; ++i) {
            const std::size_t slot = slotOf(i), modelSlot = modelSlotOf(i);
            ANEMONE_LANES {
                const std::size_t k = slot - base + l;
                const Rotation<Real> q = minimalRotation(
                    m.restX[modelSlot + l], m.restY[modelSlot + l], m.restZ[modelSlot + l],
                    s.localX[slot + l], s.localY[slot + l], s.localZ[slot + l]);
                turnW[k] = q.w;
                turnX[k] = q.x;
                turnY[k] = q.y;
                turnZ[k] = q.z;
            }
        }
        for (int i = 1; i < n; ++i) {
            const std::size_t slot = slotOf(i), modelSlot = modelSlotOf(i);
            ANEMONE_LANES {
                const bool attached = !kBreaking || i < brokenAt[l];
                const std::size_t o = slot + l;
                const std::size_t k = slot - base + l;
                const Real ex = s.localX[o], ey = s.localY[o], ez = s.localZ[o];
                Real dx, dy, dz;
                rotate(frameW[l], frameX[l], frameY[l], frameZ[l], ex, ey, ez, dx, dy, dz);
                const Real length = m.length[modelSlot + l];
                px[l] += length * dx;
                py[l] += length * dy;
                pz[l] += length * dz;
                // A detached piece that a flow past Real's range would carry to infinity stops.
                const Real driftedX = s.posX[o] + driftX[l];
                const Real driftedY = s.posY[o] + driftY[l];
                const Real driftedZ = s.posZ[o] + driftZ[l];
                const bool drifts = finite3(driftedX, driftedY, driftedZ);
                s.posX[o] = attached ? px[l] : (drifts ? driftedX : s.posX[o]);
                s.posY[o] = attached ? py[l] : (drifts ? driftedY : s.posY[o]);
                s.posZ[o] = attached ? pz[l] : (drifts ? driftedZ : s.posZ[o]);
                const Rotation<Real> g =
                    compose(Rotation<Real>{frameW[l], frameX[l], frameY[l], frameZ[l]},
                            {turnW[k], turnX[k], turnY[k], turnZ[k]});
                frameW[l] = g.w;
                frameX[l] = g.x;
                frameY[l] = g.y;
                frameZ[l] = g.z;
                // A detached piece translates: its frames stay as they were.
                s.frameW[o] = attached ? frameW[l] : s.frameW[o];
                s.frameX[o] = attached ? frameX[l] : s.frameX[o];
                s.frameY[o] = attached ? frameY[l] : s.frameY[o];
                s.frameZ[o] = attached ? frameZ[l] : s.frameZ[o];
            }
        }
        if constexpr (kMode == SolverMode::Paper) watchForFlips(oldTipX, oldTipY, oldTipZ);
    }

    // Paper (#adaptive-relaxation): the relaxed fixed point is unstable for a fiber whose load
    // is strong for the relaxation it takes; it then flips between two shapes, pass after pass,
    // instead of converging. The tip shows it: it goes back along its last move, by nearly as
    // much, twice in a row (a zig-zag; a sway's turn reverses once). Then the fiber's
    // relaxation (and turn limit) is cut to a quarter, half the fraction that flipped becomes
    // the most it takes back, and the flip is counted. A fiber whose tip keeps moving one way
    // takes back 1 % more a pass up to that ceiling, and the ceiling rises 0.1 % a pass up to
    // the settings' own, for a load that has eased. Moves under kFlipFloor of the fiber's
    // length (rounding, a settled fiber) change nothing. At 1 the fraction stays 1, so a fiber
    // that never flips keeps the bits of the plain relaxed update.
    static constexpr Real kFlipFloor = Real(1e-4), kFlipRatio = Real(0.9);
    static constexpr Real kBackOff = Real(0.25), kRecovery = Real(1.01);
    static constexpr Real kCeilingRecovery = Real(1.001);
    static constexpr Real kMinRelaxationScale = Real(1.0 / 4096.0);

    void watchForFlips(const Real* oldTipX, const Real* oldTipY, const Real* oldTipZ) {
        FiberStateT<Real>& s = state;
        const std::size_t tip = slotOf(nodeCount - 1), lb = laneBase;
        Real flipped[kLanes];
        ANEMONE_LANES {
            const std::size_t lane = lb + static_cast<std::size_t>(l);
            const Real mx = s.posX[tip + l] - oldTipX[l], my = s.posY[tip + l] - oldTipY[l],
                       mz = s.posZ[tip + l] - oldTipZ[l];
            const Real px = s.tipMoveX[lane], py = s.tipMoveY[lane], pz = s.tipMoveZ[lane];
            const Real along = mx * px + my * py + mz * pz;
            const Real move2 = mx * mx + my * my + mz * mz;
            const Real last2 = px * px + py * py + pz * pz;
            const Real floor = kFlipFloor * model.span[lane];
            const bool whole = !kBreaking || brokenAt[l] >= nodeCount;
            const bool moving = whole && move2 > floor * floor;
            const bool reverses =
                moving && along < Real(0) && move2 > kFlipRatio * kFlipRatio * last2;
            const bool flips = reverses && s.tipReversed[lane] > Real(0);
            const bool steady = moving && along > Real(0);
            s.tipReversed[lane] = reverses ? Real(1) : Real(0);
            const Real scale = s.relaxationScale[lane], ceiling = s.relaxationCeiling[lane];
            // The beam law's loads are the strong ones (a meadow in a current): it backs off at
            // the first reversal already, a pass before a flip would show (not counted: a
            // sway's turn looks the same).
            const bool backOff = flips || (beam && reverses);
            s.relaxationScale[lane] = backOff
                                          ? std::max(kBackOff * scale, kMinRelaxationScale)
                                          : (steady ? std::min(kRecovery * scale, ceiling) : scale);
            s.relaxationCeiling[lane] =
                flips ? std::max(Real(0.5) * scale, kMinRelaxationScale)
                      : (steady ? std::min(kCeilingRecovery * ceiling, Real(1)) : ceiling);
            flipped[l] = flips ? Real(1) : Real(0);
            s.tipMoveX[lane] = mx;
            s.tipMoveY[lane] = my;
            s.tipMoveZ[lane] = mz;
        }
        for (int l = 0; l < kLanes; ++l) s.flipHits[lb + l] += flipped[l] > Real(0) ? 1u : 0u;
    }
};

// ---- one build of the pass per instruction set ----------------------------------------------

// A build: the whole pass inlined (flatten, where the attributes ask for it) into a function
// compiled for one instruction set.
#define ANEMONE_PASS_BUILD(Name, attributes)                                                   \
    struct Name {                                                                              \
        template <DragModel kDrag, SolverMode kMode, bool kBreaking, class Real>               \
        attributes static void run(const FiberBlockT<kLanesOf<Real>>& block,                   \
                                   const FiberModelT<Real>& model, FiberStateT<Real>& state,   \
                                   const SnapshotData& field, double passDuration,             \
                                   const SolverConstants& constants) {                         \
            BlockPass<kDrag, kMode, kBreaking, Real>(block, model, state, field, passDuration, \
                                                     constants)                                \
                .run();                                                                        \
        }                                                                                      \
    };

// The pass of one build for a step's drag, mode and breaking. A new solver mode or drag model
// is a case in the switch over it here (-Wswitch names the one that is missing).
template <class Build, class Real, DragModel kDrag>
PassFunction<Real> passWithDrag(SolverMode mode, bool breaking) {
    auto pick = [&]<SolverMode kMode>() -> PassFunction<Real> {
        return breaking ? &Build::template run<kDrag, kMode, true, Real>
                        : &Build::template run<kDrag, kMode, false, Real>;
    };
    switch (mode) {
        case SolverMode::Paper:
            return pick.template operator()<SolverMode::Paper>();
        case SolverMode::Dynamic:
            return pick.template operator()<SolverMode::Dynamic>();
    }
    return nullptr;
}

template <class Build, class Real>
PassFunction<Real> passOf(DragModel drag, SolverMode mode, bool breaking) {
    switch (drag) {
        case DragModel::Linear:
            return passWithDrag<Build, Real, DragModel::Linear>(mode, breaking);
        case DragModel::Quadratic:
            return passWithDrag<Build, Real, DragModel::Quadratic>(mode, breaking);
    }
    return nullptr;
}

}  // namespace
}  // namespace anemone::detail
