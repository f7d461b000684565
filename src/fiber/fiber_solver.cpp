// The fiber solver: the paper's algorithm (Aliaga & Larboulette 2009, section 4) read as SPEC
// section 3 says, in two modes that share the force pass and differ in how a joint moves.
//
//   for each node from the top down to the root (eq. 13):
//       F(N_i)   = A_i V(N_i) + W_i + E_i + F_L(N_{i+1}) + F_M(N_i)   net force (W weight less
//                                                                      buoyancy, E host force)
//       F_L, F_T = parts of F along / across the segment N_{i-1}N_i
//       tan a_i  = |F_T| / (k_i L_i),  k_i = r_i^n K                   bending angle (eq. 10-11)
//       M(N_i)   = L_i (d_i x F_T),   |M| = |F_T| L_i                  moment (SPEC 3.4)
//       F_M(N_{i-1}) = |M| / L_{i-1} * unit(N_{i-1}N_{i-2} x M)        transmitted force (eq. 12)
//   then positions are rebuilt from the fixed root to the top (SPEC 3.2).
//
// A joint's state is the direction `local` of segment i in the frame of node i-1. The target of
// eq. 10 is the rest direction r turned by a_i towards F_T taken into that frame (SPEC 3.1, 3.3):
// with T = tan(a_i) * (unit part of F_T across r), target = normalize(r + T).
//   Paper:   local <- normalize((1 - w) local + w target), a relaxed fixed-point step (SPEC 3.13).
//   Dynamic: the joint's spring elongation T (u / L in eq. 10's F = k u) has inertia and damping:
//            m_eff T'' = k (T_target - T) - c_eff T' - 2 zeta sqrt(k m_eff) T', with m_eff and
//            c_eff the mass and drag coefficient of everything above the joint (the nodes whose
//            forces the joint carries), integrated by backward Euler, which is unconditionally
//            stable for any step (docs/dynamic-mode.md). At rest T = T_target: the same
//            equilibrium as Paper.
// Positions are N_i = N_{i-1} + L_i G_{i-1} local_i, so every segment keeps its length and the
// root never moves; G_i = G_{i-1} * minimalRotation(rest_i -> local_i) carries frames without
// twist. Nodes above a break drift with the flow at the break node's velocity.
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "../core/vectorize.hpp"
#include "../field/culling.hpp"
#include "../field/field_kernels.hpp"
#include "fiber_blocks.hpp"

namespace anemone::detail {
namespace {

// The lane loops: kLanes fibers at the same node, independent of each other. Every kernel below
// is written once for a scalar type Real (double: the reference; float: the fast path, decision
// 0007); literals are Real(...) so that float code never widens to double.
#define ANEMONE_LANES ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < W; ++l)

// v rotated by the unit quaternion (w, x, y, z): v + 2w (u x v) + 2 u x (u x v).
template <class Real>
inline void rotate(Real qw, Real qx, Real qy, Real qz, Real vx, Real vy, Real vz, Real& ox,
                   Real& oy, Real& oz) {
    const Real tx = Real(2) * (qy * vz - qz * vy);
    const Real ty = Real(2) * (qz * vx - qx * vz);
    const Real tz = Real(2) * (qx * vy - qy * vx);
    ox = vx + qw * tx + (qy * tz - qz * ty);
    oy = vy + qw * ty + (qz * tx - qx * tz);
    oz = vz + qw * tz + (qx * ty - qy * tx);
}

template <class Real>
struct Rotation {
    Real w, x, y, z;
};

// Stores node o's position (relative to the root) and frame (the scalar paths: contacts,
// interpolation).
template <class Real>
inline void storeNode(FiberStateT<Real>& s, std::size_t o, Vec3 p, Rotation<Real> g) {
    s.posX[o] = static_cast<Real>(p.x);
    s.posY[o] = static_cast<Real>(p.y);
    s.posZ[o] = static_cast<Real>(p.z);
    s.frameW[o] = g.w;
    s.frameX[o] = g.x;
    s.frameY[o] = g.y;
    s.frameZ[o] = g.z;
}

// The smallest positive normal number: keeps the minimal rotation's w off zero at 180 degrees.
template <class Real>
inline constexpr Real kTiny = std::numeric_limits<Real>::min();

// The joint's turn, minimalRotation(r -> e) (r the rest direction, e the joint's direction,
// r.e > -1): the shortest rotation taking r to e, so twist-free.
template <class Real>
inline Rotation<Real> minimalRotation(Real rx, Real ry, Real rz, Real ex, Real ey, Real ez) {
    const Real qw = std::max(Real(1) + rx * ex + ry * ey + rz * ez, kTiny<Real>);
    const Real qx = ry * ez - rz * ey, qy = rz * ex - rx * ez, qz = rx * ey - ry * ex;
    const Real invQ = Real(1) / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    return {qw * invQ, qx * invQ, qy * invQ, qz * invQ};
}

// g * q: the frame of node i from the frame g of node i-1 and the turn q of joint i.
template <class Real>
inline Rotation<Real> compose(Rotation<Real> g, Rotation<Real> q) {
    return {g.w * q.w - g.x * q.x - g.y * q.y - g.z * q.z,
            g.w * q.x + g.x * q.w + g.y * q.z - g.z * q.y,
            g.w * q.y - g.x * q.z + g.y * q.w + g.z * q.x,
            g.w * q.z + g.x * q.y - g.y * q.x + g.z * q.w};
}

// The frame of node i from the frame g of node i-1, turned by the joint.
template <class Real>
inline Rotation<Real> advanceFrame(Rotation<Real> g, Real rx, Real ry, Real rz, Real ex, Real ey,
                                   Real ez) {
    return compose(g, minimalRotation(rx, ry, rz, ex, ey, ez));
}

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
        const Real dragCoefficient = reynolds < Real(5e5) ? Real(1.2) : Real(0.5);  // eq. 7
        const Real scale = Real(2) * area * dragCoefficient * speed;
        fx = scale * vx;
        fy = scale * vy;
        fz = scale * vz;
        slope = scale;
    }
}

// Ceiling of tan(a) and of the spring elongation T: keeps every cosine, sine and product finite
// for any force (its square stays finite); a joint there is bent 90 degrees to within 1e-18 rad.
template <class Real>
inline constexpr Real kMaxTangent = std::is_same_v<Real, float> ? Real(1e18) : Real(1e100);

// x - x is 0 for a finite x and NaN otherwise: a finiteness test that vectorises.
template <class Real>
inline bool finite3(Real x, Real y, Real z) {
    return (x - x) == Real(0) && (y - y) == Real(0) && (z - z) == Real(0);
}

// Keeps every attached node outside the obstacles (the paper's future work on rocks), without
// changing a segment's length: from the first node found inside, the chain is rebuilt with each
// node that would be inside pushed out along the obstacle's outward direction and its segment
// turned to reach it; the joint's state is set to the turned direction (an inelastic contact: the
// dynamic mode's joint rate is cleared). Scalar, in double, and only for the lanes that touch
// something.
template <SolverMode kMode, class Real>
void resolveContacts(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& m,
                     FiberStateT<Real>& s, const Obstacles& obstacles) {
    constexpr int W = kLanesOf<Real>;
    const std::size_t base = block.base, lb = block.laneBase;
    const int n = block.nodeCount;
    for (int l = 0; l < W; ++l) {
        const int end = std::min(n, s.brokenAt[lb + l]);
        auto slot = [&](int i) {
            return base + static_cast<std::size_t>(i) * W + static_cast<std::size_t>(l);
        };
        auto modelSlot = [&](int i) {
            return block.modelBase + static_cast<std::size_t>(i) * W + static_cast<std::size_t>(l);
        };
        const Vec3 root{s.rootX[lb + l], s.rootY[lb + l], s.rootZ[lb + l]};
        auto position = [&](std::size_t o) { return Vec3{s.posX[o], s.posY[o], s.posZ[o]}; };
        Vec3 outward;
        int first = -1;
        for (int i = 1; i < end && first < 0; ++i) {
            if (obstacles.signedDistance(root + position(slot(i)), outward) < 0.0) first = i;
        }
        if (first < 0) continue;
        const std::size_t start = slot(first - 1);
        Vec3 p = position(start);  // relative to the root, as stored
        Rotation<Real> g{s.frameW[start], s.frameX[start], s.frameY[start], s.frameZ[start]};
        for (int i = first; i < end; ++i) {
            const std::size_t o = slot(i), mo = modelSlot(i);
            const Vec3 r{m.restX[mo], m.restY[mo], m.restZ[mo]};
            const double length = m.length[mo];
            Real ex = s.localX[o], ey = s.localY[o], ez = s.localZ[o];
            Real rdx, rdy, rdz;
            rotate(g.w, g.x, g.y, g.z, ex, ey, ez, rdx, rdy, rdz);
            Vec3 d{rdx, rdy, rdz};
            Vec3 q = p + length * d;
            if (obstacles.signedDistance(root + q, outward) < 0.0) {
                // Turn the segment, on the sphere of radius L around the node below (outside
                // already), from its direction towards the obstacle's outward direction there,
                // by bisection to the first direction that is outside (1e-6 of the segment past
                // the surface).
                Vec3 away;
                (void)obstacles.signedDistance(root + p, away);
                const double clearance = 1e-6 * length;
                auto outside = [&](Vec3 direction) {
                    return obstacles.signedDistance(root + p + length * direction, outward) >=
                           clearance;
                };
                // The outward direction of a rough rock can point into a bump: then try leaning
                // it up, then straight up.
                for (const Vec3 candidate :
                     {away, glm::normalize(away + Vec3{0, 0, 1}), Vec3{0, 0, 1}, -d}) {
                    if (outside(candidate)) {
                        away = candidate;
                        break;
                    }
                }
                auto direction = [&](double t) {
                    const Vec3 blend = (1.0 - t) * d + t * away;
                    const double norm = glm::length(blend);
                    return norm > 1e-12 ? blend / norm : away;
                };
                double lo = 0.0, hi = 1.0;
                if (outside(away)) {
                    for (int k = 0; k < 30; ++k) {  // 2^-30 of the turn
                        const double mid = 0.5 * (lo + hi);
                        (outside(direction(mid)) ? hi : lo) = mid;
                    }
                }
                d = direction(hi);
                // The joint's new direction in the parent's frame. A contact may turn a joint
                // past 90 degrees from its rest direction (a fiber wrapping over a rock), up to
                // 170 (the minimal rotation from the rest direction is defined short of 180).
                Real lx, ly, lz;
                rotate(g.w, -g.x, -g.y, -g.z, static_cast<Real>(d.x), static_cast<Real>(d.y),
                       static_cast<Real>(d.z), lx, ly, lz);
                Vec3 e{lx, ly, lz};
                const double along = glm::dot(e, r);
                if (along < -0.985) e = e + (-0.985 - along) * r;
                e = glm::normalize(e);
                ex = s.localX[o] = static_cast<Real>(e.x);
                ey = s.localY[o] = static_cast<Real>(e.y);
                ez = s.localZ[o] = static_cast<Real>(e.z);
                rotate(g.w, g.x, g.y, g.z, ex, ey, ez, rdx, rdy, rdz);
                q = p + length * Vec3{rdx, rdy, rdz};
                if constexpr (kMode == SolverMode::Dynamic) {
                    // Past 90 degrees the joint is held saturated in the contact's direction;
                    // the next pass's contacts turn it on.
                    const Vec3 t = springElongation(Vec3{ex, ey, ez}, r);
                    s.tanX[o] = static_cast<Real>(t.x);
                    s.tanY[o] = static_cast<Real>(t.y);
                    s.tanZ[o] = static_cast<Real>(t.z);
                    s.rateX[o] = s.rateY[o] = s.rateZ[o] = Real(0);
                }
            }
            g = advanceFrame(g, m.restX[mo], m.restY[mo], m.restZ[mo], ex, ey, ez);
            storeNode(s, o, q, g);
            p = q;
        }
    }
}

// Per-thread scratch of a pass, reused (no allocation once warmed up): the culled snapshot, the
// flow at the block's nodes, the joints' targets there (and the drag slopes, Dynamic), and zeros
// standing for host forces when there are none.
template <class Real>
struct PassScratch {
    FieldSnapshot culled;
    LaneArray<Real> flow, bend, noForce;
};
template <class Real>
PassScratch<Real>& passScratch() {
    thread_local PassScratch<Real> scratch;
    return scratch;
}

// kBreaking: some fiber of the world has a finite breaking force. Without, every node stays
// attached and the pass skips the breaking test and the drift of detached pieces.
template <DragModel kDrag, SolverMode kMode, bool kBreaking, class Real>
void runPass(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& m,
             FiberStateT<Real>& s, const FieldSnapshot& field, double passDuration,
             const SolverConstants& c) {
    constexpr int W = kLanesOf<Real>;
    const std::size_t base = block.base, modelBase = block.modelBase;
    const int n = block.nodeCount;
    const std::size_t lb = block.laneBase;
    const Real w = static_cast<Real>(c.relaxation);
    const Real h = static_cast<Real>(passDuration);
    const Real maxTurnChord = static_cast<Real>(c.maxTurnChord);
    const Real gravityX = static_cast<Real>(c.gravity.x), gravityY = static_cast<Real>(c.gravity.y),
               gravityZ = static_cast<Real>(c.gravity.z);
    const Real reynoldsPerSpeedRadius = static_cast<Real>(c.density * 2.0 / c.viscosity);
    const Real structuralDamping = static_cast<Real>(c.structuralDamping);
    const int* brokenAt = &s.brokenAt[lb];

    // 0. Anchored roots ride on their parent node, turned by its frame (SPEC 3.16). The nodes
    // are still where the last rebuild put them, relative to the root as it was then: the field
    // is sampled there (`origin`), and a detached piece keeps its world position by moving back
    // as much as its root moved.
    Real originX[W], originY[W], originZ[W];
    ANEMONE_LANES {
        originX[l] = s.rootX[lb + l];
        originY[l] = s.rootY[lb + l];
        originZ[l] = s.rootZ[lb + l];
    }
    Real rootShiftX[W] = {}, rootShiftY[W] = {}, rootShiftZ[W] = {};
    for (int l = 0; l < W; ++l) {
        const std::int64_t parent = m.anchorSlot[lb + l];
        if (parent < 0) continue;
        const auto p = static_cast<std::size_t>(parent);
        const auto parentLane = static_cast<std::size_t>(m.anchorLane[lb + l]);
        const Real qw = s.frameW[p], qx = s.frameX[p], qy = s.frameY[p], qz = s.frameZ[p];
        Real ox, oy, oz, ax, ay, az;
        rotate(qw, qx, qy, qz, m.anchorOffsetX[lb + l], m.anchorOffsetY[lb + l],
               m.anchorOffsetZ[lb + l], ox, oy, oz);
        rotate(qw, qx, qy, qz, m.restX[modelBase + l], m.restY[modelBase + l],
               m.restZ[modelBase + l], ax, ay, az);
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
    // 1. The field at every node (eq. 1); with culling, only the singularities that reach the
    // block's bounds, windowed.
    PassScratch<Real>& scratch = passScratch<Real>();
    const FieldSnapshot* sampled = &field;
    if (c.cull != nullptr) {
        FieldSnapshot& local = scratch.culled;
        Vec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
        for (int i = 0; i < n; ++i) {
            const std::size_t o = base + static_cast<std::size_t>(i) * W;
            for (int l = 0; l < W; ++l) {
                const Vec3 p{originX[l] + s.posX[o + l], originY[l] + s.posY[o + l],
                             originZ[l] + s.posZ[o + l]};
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
        }
        c.cull->select(field, lo, hi, local);
        sampled = &local;
    }
    // The flow at the block's nodes lives only through this pass: a scratch of the thread's,
    // indexed by slot - base, so the step streams no velocity arrays through memory.
    LaneArray<Real>& flow = scratch.flow;
    const std::size_t blockSlots = static_cast<std::size_t>(n) * W;
    if (flow.size() < 3 * blockSlots) flow.resize(3 * blockSlots);
    Real* const velocityX = flow.data();
    Real* const velocityY = velocityX + blockSlots;
    Real* const velocityZ = velocityY + blockSlots;
    // Several nodes a call (8, 4, 2, 1: any count in at most log2 + 1 calls): each singularity's
    // constants are then read once for up to 128 points.
    auto sampleNodes = [&]<int kNodes>(int first) {
        constexpr int kPoints = kNodes * W;
        const std::size_t k = static_cast<std::size_t>(first) * W;
        Real atX[kPoints], atY[kPoints], atZ[kPoints];  // world positions
        for (int j = 0; j < kNodes; ++j) {
            const std::size_t o = base + k + static_cast<std::size_t>(j) * W;
            Real* const x = atX + j * W;
            Real* const y = atY + j * W;
            Real* const z = atZ + j * W;
            ANEMONE_LANES {
                x[l] = originX[l] + s.posX[o + l];
                y[l] = originY[l] + s.posY[o + l];
                z[l] = originZ[l] + s.posZ[o + l];
            }
        }
        sampleLanes<kPoints>(*sampled, atX, atY, atZ, velocityX + k, velocityY + k, velocityZ + k);
    };
    int sampledNodes = 0;
    for (; sampledNodes + 8 <= n; sampledNodes += 8)
        sampleNodes.template operator()<8>(sampledNodes);
    if (sampledNodes + 4 <= n) {
        sampleNodes.template operator()<4>(sampledNodes);
        sampledNodes += 4;
    }
    if (sampledNodes + 2 <= n) {
        sampleNodes.template operator()<2>(sampledNodes);
        sampledNodes += 2;
    }
    if (sampledNodes < n) sampleNodes.template operator()<1>(sampledNodes);
    // Host forces: read only when the world has any (almost never), else zeros from the scratch.
    const Real *externalX = nullptr, *externalY = nullptr, *externalZ = nullptr;
    if (c.externalForces) {
        externalX = &s.externalX[base];
        externalY = &s.externalY[base];
        externalZ = &s.externalZ[base];
    } else {
        LaneArray<Real>& zeros = scratch.noForce;  // never written: stays zeros
        if (zeros.size() < blockSlots) zeros.resize(blockSlots, Real(0));
        externalX = externalY = externalZ = zeros.data();
    }

    // 2. Top-to-root force pass, in three loops. The first follows the chain: a node's net force
    // needs the forces the node above passes down (F_L and F_M, eq. 12-13), and it does nothing
    // else but keep F_T. The others find each joint's target and move the joint, which nothing
    // else in the pass reads: their iterations are independent, so the processor overlaps them
    // instead of waiting, node after node, on one long chain of roots and divisions (decision
    // 0008). carryL = F_L(N_{i+1}), carryM = F_M(N_i).
    LaneArray<Real>& bend = scratch.bend;
    const std::size_t bendSize = (kMode == SolverMode::Dynamic ? 8 : 7) * blockSlots;
    if (bend.size() < bendSize) bend.resize(bendSize);
    Real* const acrossX = bend.data();  // F_T / |F_T|
    Real* const acrossY = acrossX + blockSlots;
    Real* const acrossZ = acrossY + blockSlots;
    Real* const acrossNorm = acrossZ + blockSlots;  // |F_T|
    // Paper: the joint's target direction in the parent's frame, cos(a) (r + T) (unit).
    // Dynamic: the target spring elongation T, and the drag slope.
    Real* const targetX = acrossNorm + blockSlots;
    Real* const targetY = targetX + blockSlots;
    Real* const targetZ = targetY + blockSlots;
    Real* const dragSlope = targetZ + blockSlots;
    Real carryLX[W], carryLY[W], carryLZ[W], carryMX[W], carryMY[W], carryMZ[W];
    int breakCandidate[W];
    unsigned clamps[W] = {}, guards[W];
    // kGuard: a net force that is not finite (a NaN or an infinity, which would otherwise reach
    // every node below) is replaced by zero, and counted. Without, it is only counted.
    auto chain = [&]<bool kGuard>() {
        ANEMONE_LANES {
            carryLX[l] = carryLY[l] = carryLZ[l] = carryMX[l] = carryMY[l] = carryMZ[l] = Real(0);
            breakCandidate[l] = brokenAt[l];
            guards[l] = 0u;
        }
        // Current segment direction d = N_{i-1}N_i / L_i: at node i it is the parent direction
        // found at node i+1, so each is computed once.
        Real dirX[W], dirY[W], dirZ[W];
        if (n >= 2) {
            const std::size_t o = base + static_cast<std::size_t>(n - 1) * W;
            const std::size_t mo = modelBase + static_cast<std::size_t>(n - 1) * W;
            ANEMONE_LANES {
                dirX[l] = (s.posX[o + l] - s.posX[o - W + l]) * m.inverseLength[mo + l];
                dirY[l] = (s.posY[o + l] - s.posY[o - W + l]) * m.inverseLength[mo + l];
                dirZ[l] = (s.posZ[o + l] - s.posZ[o - W + l]) * m.inverseLength[mo + l];
            }
        }
        for (int i = n - 1; i >= 1; --i) {
            const std::size_t o = base + static_cast<std::size_t>(i) * W;
            const std::size_t op = o - W;  // node i-1
            const std::size_t mo = modelBase + static_cast<std::size_t>(i) * W, mop = mo - W;
            // Direction of segment i-1, N_{i-2}N_{i-1} / L_{i-1}; the root's virtual segment is its
            // rest axis, with L_1 stored at the root (SPEC 3.7).
            Real parentX[W], parentY[W], parentZ[W];
            if (i == 1) {
                ANEMONE_LANES {
                    parentX[l] = s.rootAxisX[lb + l];
                    parentY[l] = s.rootAxisY[lb + l];
                    parentZ[l] = s.rootAxisZ[lb + l];
                }
            } else {
                const std::size_t opp = op - W;  // node i-2
                ANEMONE_LANES {
                    parentX[l] = (s.posX[op + l] - s.posX[opp + l]) * m.inverseLength[mop + l];
                    parentY[l] = (s.posY[op + l] - s.posY[opp + l]) * m.inverseLength[mop + l];
                    parentZ[l] = (s.posZ[op + l] - s.posZ[opp + l]) * m.inverseLength[mop + l];
                }
            }
            ANEMONE_LANES {
                const Real attached = (!kBreaking || i < brokenAt[l]) ? Real(1) : Real(0);
                // Net force (eq. 13).
                Real fx, fy, fz, slope;
                const std::size_t k = o - base + l;  // the slot within the block
                dragForce<kDrag>(reynoldsPerSpeedRadius, m.dragArea[mo + l], m.radius[mo + l],
                                 velocityX[k], velocityY[k], velocityZ[k], fx, fy, fz, slope);
                if constexpr (kMode == SolverMode::Dynamic) dragSlope[k] = attached * slope;
                const Real weight = m.buoyantMass[mo + l];
                fx = attached * (fx + weight * gravityX + externalX[k]) + carryLX[l] + carryMX[l];
                fy = attached * (fy + weight * gravityY + externalY[k]) + carryLY[l] + carryMY[l];
                fz = attached * (fz + weight * gravityZ + externalZ[k]) + carryLZ[l] + carryMZ[l];
                const bool finite = finite3(fx, fy, fz);
                guards[l] += finite ? 0u : 1u;
                if constexpr (kGuard) {
                    fx = finite ? fx : Real(0);
                    fy = finite ? fy : Real(0);
                    fz = finite ? fz : Real(0);
                }
                // The force carried to the node breaks a whole fiber above a threshold
                // (section 4.3); going down, the lowest node over the threshold wins. A fiber
                // breaks once: the stump stays.
                if constexpr (kBreaking) {
                    const Real force2 = fx * fx + fy * fy + fz * fz;
                    const Real threshold2 = m.breakingForceSquared[lb + l];
                    breakCandidate[l] =
                        ((brokenAt[l] == n) & (force2 > threshold2)) ? i : breakCandidate[l];
                }

                // F = F_L + F_T, F_L passed down as the same world vector (SPEC 3.5).
                const Real dx = dirX[l], dy = dirY[l], dz = dirZ[l];
                const Real along = fx * dx + fy * dy + fz * dz;
                const Real tx = fx - along * dx, ty = fy - along * dy, tz = fz - along * dz;
                const Real transverse = std::sqrt(tx * tx + ty * ty + tz * tz);
                carryLX[l] = along * dx;
                carryLY[l] = along * dy;
                carryLZ[l] = along * dz;

                // The force the moment M = L (d x F_T) (SPEC 3.4) transmits, eq. 12:
                // |M| / L_{i-1} * unit(N_{i-1}N_{i-2} x M), N_{i-1}N_{i-2} = -p. Since F_T = F -
                // (F.d) d, -p x (d x F_T) = (p.d) F - (p.F) d =: c, straight from F, and |M| = L
                // |F_T|, so the force is (L / L_{i-1}) (|F_T| / |c|) c. (Not sqrt(|F_T|^2 / |c|^2):
                // that overflows for a nearly vanishing c.)
                const Real length = m.length[mo + l];
                const Real px = parentX[l], py = parentY[l], pz = parentZ[l];
                const Real pd = px * dx + py * dy + pz * dz, pf = px * fx + py * fy + pz * fz;
                const Real cx = pd * fx - pf * dx, cy = pd * fy - pf * dy, cz = pd * fz - pf * dz;
                const Real c2 = cx * cx + cy * cy + cz * cz;
                const Real ratio = c2 > Real(0) ? transverse / std::sqrt(c2) : Real(0);
                const Real scaleM = length * m.inverseLength[mop + l] * ratio;
                carryMX[l] = scaleM * cx;
                carryMY[l] = scaleM * cy;
                carryMZ[l] = scaleM * cz;
                dirX[l] = px;  // node i-1's segment direction
                dirY[l] = py;
                dirZ[l] = pz;
                s.moment[o + l] = length * transverse;  // |M(N_i)|
                // F_T for the targets, as |F_T| and a unit vector, so that the bend's direction is
                // found at any scale of force (a 1e-21 N force on a fiber 1e38 times as soft).
                const Real inverseTransverse =
                    transverse >= kTiny<Real> ? Real(1) / transverse : Real(0);
                acrossX[k] = tx * inverseTransverse;
                acrossY[k] = ty * inverseTransverse;
                acrossZ[k] = tz * inverseTransverse;
                acrossNorm[k] = transverse;
            }
        }
    };
    // The net forces are almost always finite: the chain runs without the guard on its critical
    // path, and once more with it where some force was not.
    chain.template operator()<false>();
    unsigned nonFinite = 0;
    ANEMONE_LANES nonFinite += guards[l];
    if (nonFinite != 0) chain.template operator()<true>();

    // The joints' targets: independent from node to node.
    for (int i = n - 1; i >= 1; --i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        const std::size_t op = o - W;  // node i-1
        const std::size_t mo = modelBase + static_cast<std::size_t>(i) * W;
        ANEMONE_LANES {
            const std::size_t k = o - base + l;
            const Real transverse = acrossNorm[k];
            // Bending, eq. 10: tan a = |F_T| / (k L).
            const Real rawTangent = transverse * m.bendCompliance[mo + l];
            clamps[l] += rawTangent > kMaxTangent<Real> ? 1u : 0u;
            const Real tangent = std::min(rawTangent, kMaxTangent<Real>);
            // F_T's direction in the parent's frame (inverse rotation by G_{i-1}), then its unit
            // part across the rest direction r: T_target = tan a * that (SPEC 3.3). Within
            // 1e-20 rad of r, F_T has no direction across it (and tan a / |b| would overflow).
            Real gx, gy, gz;
            rotate(s.frameW[op + l], -s.frameX[op + l], -s.frameY[op + l], -s.frameZ[op + l],
                   acrossX[k], acrossY[k], acrossZ[k], gx, gy, gz);
            const Real rx = m.restX[mo + l], ry = m.restY[mo + l], rz = m.restZ[mo + l];
            const Real gr = gx * rx + gy * ry + gz * rz;
            const Real bx = gx - gr * rx, by = gy - gr * ry, bz = gz - gr * rz;
            const Real bNorm = std::sqrt(bx * bx + by * by + bz * bz);
            const bool bends = bNorm > Real(1e-20);
            const Real toward = bends ? tangent / bNorm : Real(0);
            if constexpr (kMode == SolverMode::Paper) {
                // cos(a) (r + T) is the unit target; with no direction to bend in, r itself.
                const Real unit =
                    bends ? Real(1) / std::sqrt(Real(1) + tangent * tangent) : Real(1);
                targetX[k] = unit * (rx + toward * bx);
                targetY[k] = unit * (ry + toward * by);
                targetZ[k] = unit * (rz + toward * bz);
            } else {
                targetX[k] = toward * bx;
                targetY[k] = toward * by;
                targetZ[k] = toward * bz;
            }
        }
    }

    // The joints. Dynamic sums the mass and drag slope of the attached nodes above each joint,
    // top down.
    const Real maxTurnChord2 = maxTurnChord * maxTurnChord;
    Real massAbove[W] = {}, slopeAbove[W] = {};
    for (int i = n - 1; i >= 1; --i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        const std::size_t mo = modelBase + static_cast<std::size_t>(i) * W;
        ANEMONE_LANES {
            const Real attached = (!kBreaking || i < brokenAt[l]) ? Real(1) : Real(0);
            const std::size_t k = o - base + l;
            Real ex, ey, ez, e2;
            if constexpr (kMode == SolverMode::Paper) {
                // Relaxed update of the joint (SPEC 3.13) between unit directions; both lie within
                // 90 degrees of r, so the blend never vanishes.
                const Real toX = targetX[k], toY = targetY[k], toZ = targetZ[k];
                const Real oldX = s.localX[o + l], oldY = s.localY[o + l], oldZ = s.localZ[o + l];
                const Real stepX = w * (toX - oldX), stepY = w * (toY - oldY),
                           stepZ = w * (toZ - oldZ);
                // A joint turns at most maxTurn per pass (the chord of that angle): under a
                // saturating load every joint would otherwise jump towards 90 degrees at once and
                // the chain curl up into a folded fixed point. Only the direction is kept, so
                // old + (maxTurnChord / chord) step is taken as chord old + maxTurnChord step.
                const Real chord2 = stepX * stepX + stepY * stepY + stepZ * stepZ;
                const bool limited = chord2 > maxTurnChord2;
                const Real oldScale = limited ? std::sqrt(chord2) : Real(1);
                const Real stepScale = limited ? maxTurnChord : Real(1);
                ex = oldScale * oldX + stepScale * stepX;
                ey = oldScale * oldY + stepScale * stepY;
                ez = oldScale * oldZ + stepScale * stepZ;
                // A joint a contact turned past 90 degrees comes back through a blend that could
                // vanish; it then restarts from the target.
                const Real blend2 = ex * ex + ey * ey + ez * ez;
                const bool vanishes = !(blend2 > Real(1e-12) * oldScale * oldScale);
                ex = vanishes ? toX : ex;
                ey = vanishes ? toY : ey;
                ez = vanishes ? toZ : ez;
                e2 = vanishes ? toX * toX + toY * toY + toZ * toZ : blend2;
            } else {
                // Backward Euler on m T'' = k (T_t - T) - c T': with w2 = k / m and
                // g = c / m, T'_new = (T' + h w2 (T_t - T)) / (1 + h g + h^2 w2).
                const Real length = m.length[mo + l];
                massAbove[l] += attached * m.nodeMass[mo + l];
                slopeAbove[l] += dragSlope[k];
                const Real w2 = Real(1) / (m.bendCompliance[mo + l] * length * massAbove[l]);
                const Real gamma =
                    slopeAbove[l] / massAbove[l] + Real(2) * structuralDamping * std::sqrt(w2);
                const Real denominator = Real(1) + h * gamma + h * h * w2;
                Real jx = s.tanX[o + l], jy = s.tanY[o + l], jz = s.tanZ[o + l];
                const Real vx = (s.rateX[o + l] + h * w2 * (targetX[k] - jx)) / denominator;
                const Real vy = (s.rateY[o + l] + h * w2 * (targetY[k] - jy)) / denominator;
                const Real vz = (s.rateZ[o + l] + h * w2 * (targetZ[k] - jz)) / denominator;
                jx += h * vx;
                jy += h * vy;
                jz += h * vz;
                // Keep T across r, and under the ceiling.
                const Real rx = m.restX[mo + l], ry = m.restY[mo + l], rz = m.restZ[mo + l];
                const Real jr = jx * rx + jy * ry + jz * rz;
                jx -= jr * rx;
                jy -= jr * ry;
                jz -= jr * rz;
                const Real jNorm = std::sqrt(jx * jx + jy * jy + jz * jz);
                clamps[l] += jNorm > kMaxTangent<Real> ? 1u : 0u;
                const Real shrink = jNorm > kMaxTangent<Real> ? kMaxTangent<Real> / jNorm : Real(1);
                jx *= shrink;
                jy *= shrink;
                jz *= shrink;
                // A detached joint keeps its state.
                s.tanX[o + l] = attached > Real(0) ? jx : s.tanX[o + l];
                s.tanY[o + l] = attached > Real(0) ? jy : s.tanY[o + l];
                s.tanZ[o + l] = attached > Real(0) ? jz : s.tanZ[o + l];
                s.rateX[o + l] = attached > Real(0) ? vx : s.rateX[o + l];
                s.rateY[o + l] = attached > Real(0) ? vy : s.rateY[o + l];
                s.rateZ[o + l] = attached > Real(0) ? vz : s.rateZ[o + l];
                ex = rx + jx;
                ey = ry + jy;
                ez = rz + jz;
                e2 = ex * ex + ey * ey + ez * ez;
            }
            const Real invE = Real(1) / std::sqrt(e2);
            s.localX[o + l] = attached > Real(0) ? ex * invE : s.localX[o + l];
            s.localY[o + l] = attached > Real(0) ? ey * invE : s.localY[o + l];
            s.localZ[o + l] = attached > Real(0) ? ez * invE : s.localZ[o + l];
        }
    }
    // The root: what the chain carries plus the drag and weight at the root itself (SPEC 3.7).
    ANEMONE_LANES {
        Real fx, fy, fz, slope;
        dragForce<kDrag>(reynoldsPerSpeedRadius, m.dragArea[modelBase + l], m.radius[modelBase + l],
                         velocityX[l], velocityY[l], velocityZ[l], fx, fy, fz, slope);
        const Real weight = m.buoyantMass[modelBase + l];
        fx += weight * gravityX + externalX[l] + carryLX[l] + carryMX[l];
        fy += weight * gravityY + externalY[l] + carryLY[l] + carryMY[l];
        fz += weight * gravityZ + externalZ[l] + carryLZ[l] + carryMZ[l];
        const bool finite = finite3(fx, fy, fz);
        guards[l] += finite ? 0u : 1u;
        s.rootForceX[lb + l] = finite ? fx : Real(0);
        s.rootForceY[lb + l] = finite ? fy : Real(0);
        s.rootForceZ[lb + l] = finite ? fz : Real(0);
        s.moment[base + l] = Real(0);
        if constexpr (kBreaking) {
            const Real force2 = finite ? fx * fx + fy * fy + fz * fz : Real(0);
            // Over the threshold at the root: everything above it detaches.
            const Real threshold2 = m.breakingForceSquared[lb + l];
            breakCandidate[l] =
                ((brokenAt[l] == n) & (force2 > threshold2)) ? 1 : breakCandidate[l];
        }
    }
    for (int l = 0; l < W; ++l) {
        s.clampHits[lb + l] += clamps[l];
        s.guardHits[lb + l] += guards[l];
        if (breakCandidate[l] < s.brokenAt[lb + l]) {
            s.brokenAt[lb + l] = breakCandidate[l];
            s.newBreak[lb + l] = breakCandidate[l];
        }
    }

    // 3. Rebuild root to top, relative to the root. Detached nodes drift with the flow at the
    // break node's velocity.
    Real gw[W], gx[W], gy[W], gz[W], px[W], py[W], pz[W];
    Real driftX[W] = {}, driftY[W] = {}, driftZ[W] = {};
    for (int l = 0; l < (kBreaking ? W : 0); ++l) {
        const std::size_t b = static_cast<std::size_t>(std::min(brokenAt[l], n - 1)) * W + l;
        const Real x = h * velocityX[b], y = h * velocityY[b], z = h * velocityZ[b];
        const bool finite = finite3(x, y, z);
        driftX[l] = (finite ? x : Real(0)) - rootShiftX[l];
        driftY[l] = (finite ? y : Real(0)) - rootShiftY[l];
        driftZ[l] = (finite ? z : Real(0)) - rootShiftZ[l];
    }
    ANEMONE_LANES {
        gw[l] = s.rootQw[lb + l];
        gx[l] = s.rootQx[lb + l];
        gy[l] = s.rootQy[lb + l];
        gz[l] = s.rootQz[lb + l];
        px[l] = s.posX[base + l] = Real(0);
        py[l] = s.posY[base + l] = Real(0);
        pz[l] = s.posZ[base + l] = Real(0);
        s.frameW[base + l] = gw[l];
        s.frameX[base + l] = gx[l];
        s.frameY[base + l] = gy[l];
        s.frameZ[base + l] = gz[l];
    }
    // Every joint's turn first, independent from node to node (the force pass's scratch is free
    // again); the chain from the root then only composes and rotates.
    Real* const turnW = bend.data();
    Real* const turnX = turnW + blockSlots;
    Real* const turnY = turnX + blockSlots;
    Real* const turnZ = turnY + blockSlots;
    for (int i = 1; i < n; ++i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        const std::size_t mo = modelBase + static_cast<std::size_t>(i) * W;
        ANEMONE_LANES {
            const std::size_t k = o - base + l;
            const Rotation<Real> q =
                minimalRotation(m.restX[mo + l], m.restY[mo + l], m.restZ[mo + l], s.localX[o + l],
                                s.localY[o + l], s.localZ[o + l]);
            turnW[k] = q.w;
            turnX[k] = q.x;
            turnY[k] = q.y;
            turnZ[k] = q.z;
        }
    }
    for (int i = 1; i < n; ++i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        const std::size_t mo = modelBase + static_cast<std::size_t>(i) * W;
        ANEMONE_LANES {
            const bool attached = !kBreaking || i < brokenAt[l];
            const std::size_t k = o - base + l;
            const Real ex = s.localX[o + l], ey = s.localY[o + l], ez = s.localZ[o + l];
            Real dx, dy, dz;
            rotate(gw[l], gx[l], gy[l], gz[l], ex, ey, ez, dx, dy, dz);
            const Real length = m.length[mo + l];
            px[l] += length * dx;
            py[l] += length * dy;
            pz[l] += length * dz;
            // A detached piece that a flow past Real's range would carry to infinity stops.
            const Real driftedX = s.posX[o + l] + driftX[l];
            const Real driftedY = s.posY[o + l] + driftY[l];
            const Real driftedZ = s.posZ[o + l] + driftZ[l];
            const bool drifts = finite3(driftedX, driftedY, driftedZ);
            s.posX[o + l] = attached ? px[l] : (drifts ? driftedX : s.posX[o + l]);
            s.posY[o + l] = attached ? py[l] : (drifts ? driftedY : s.posY[o + l]);
            s.posZ[o + l] = attached ? pz[l] : (drifts ? driftedZ : s.posZ[o + l]);
            const Rotation<Real> g = compose(Rotation<Real>{gw[l], gx[l], gy[l], gz[l]},
                                             {turnW[k], turnX[k], turnY[k], turnZ[k]});
            gw[l] = g.w;
            gx[l] = g.x;
            gy[l] = g.y;
            gz[l] = g.z;
            // A detached piece translates: its frames stay as they were.
            s.frameW[o + l] = attached ? gw[l] : s.frameW[o + l];
            s.frameX[o + l] = attached ? gx[l] : s.frameX[o + l];
            s.frameY[o + l] = attached ? gy[l] : s.frameY[o + l];
            s.frameZ[o + l] = attached ? gz[l] : s.frameZ[o + l];
        }
    }
    if (c.obstacles != nullptr && !c.obstacles->empty())
        resolveContacts<kMode>(block, m, s, *c.obstacles);
}

}  // namespace

template <class Real>
void stepBlock(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
               FiberStateT<Real>& state, const FieldSnapshot& snapshot, double passDuration,
               const SolverConstants& constants) {
    auto run = [&]<DragModel kDrag, SolverMode kMode>() {
        model.breakingEnabled
            ? runPass<kDrag, kMode, true>(block, model, state, snapshot, passDuration, constants)
            : runPass<kDrag, kMode, false>(block, model, state, snapshot, passDuration, constants);
    };
    const bool linear = constants.drag == DragModel::Linear;
    if (constants.mode == SolverMode::Paper) {
        linear ? run.template operator()<DragModel::Linear, SolverMode::Paper>()
               : run.template operator()<DragModel::Quadratic, SolverMode::Paper>();
    } else {
        linear ? run.template operator()<DragModel::Linear, SolverMode::Dynamic>()
               : run.template operator()<DragModel::Quadratic, SolverMode::Dynamic>();
    }
}

template <class Real>
void interpolateBlock(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& m,
                      FiberStateT<Real>& s) {
    constexpr int W = kLanesOf<Real>;
    constexpr int kGuides = FiberModelT<Real>::kGuides;
    const std::size_t base = block.base, lb = block.laneBase;
    for (int l = 0; l < block.activeLanes; ++l) {
        const std::size_t lane = lb + static_cast<std::size_t>(l);
        Rotation<Real> g{s.rootQw[lane], s.rootQx[lane], s.rootQy[lane], s.rootQz[lane]};
        Vec3 p{0, 0, 0};  // relative to the root
        storeNode(s, base + static_cast<std::size_t>(l), p, g);
        for (int i = 1; i < block.nodeCount; ++i) {
            const std::size_t o =
                base + static_cast<std::size_t>(i) * W + static_cast<std::size_t>(l);
            const std::size_t mo =
                block.modelBase + static_cast<std::size_t>(i) * W + static_cast<std::size_t>(l);
            Vec3 bend{0, 0, 0};
            for (int k = 0; k < kGuides; ++k) {
                const std::size_t at = lane * kGuides + static_cast<std::size_t>(k);
                const double weight = m.guideWeight[at];
                if (weight == 0.0) continue;
                const std::size_t step = static_cast<std::size_t>(i) * W;
                const auto guide = static_cast<std::size_t>(m.guideSlot[at]) + step;
                const auto guideModel = static_cast<std::size_t>(m.guideModelSlot[at]) + step;
                const Vec3 e{s.localX[guide], s.localY[guide], s.localZ[guide]},
                    r{m.restX[guideModel], m.restY[guideModel], m.restZ[guideModel]};
                bend += weight * springElongation(e, r);
            }
            const Vec3 r{m.restX[mo], m.restY[mo], m.restZ[mo]};
            bend -= glm::dot(bend, r) * r;  // across this fiber's own rest direction
            const Vec3 e = glm::normalize(r + bend);
            const Real ex = static_cast<Real>(e.x), ey = static_cast<Real>(e.y),
                       ez = static_cast<Real>(e.z);
            s.localX[o] = ex;
            s.localY[o] = ey;
            s.localZ[o] = ez;
            Real dx, dy, dz;
            rotate(g.w, g.x, g.y, g.z, ex, ey, ez, dx, dy, dz);
            p += static_cast<double>(m.length[mo]) * Vec3{dx, dy, dz};
            g = advanceFrame(g, m.restX[mo], m.restY[mo], m.restZ[mo], ex, ey, ez);
            storeNode(s, o, p, g);
        }
    }
}

#define ANEMONE_INSTANTIATE(Real)                                                               \
    template void stepBlock<Real>(const FiberBlockT<kLanesOf<Real>>&, const FiberModelT<Real>&, \
                                  FiberStateT<Real>&, const FieldSnapshot&, double,             \
                                  const SolverConstants&);                                      \
    template void interpolateBlock<Real>(const FiberBlockT<kLanesOf<Real>>&,                    \
                                         const FiberModelT<Real>&, FiberStateT<Real>&);
ANEMONE_INSTANTIATE(double)
ANEMONE_INSTANTIATE(float)
#undef ANEMONE_INSTANTIATE

}  // namespace anemone::detail
