#include "contact_response.hpp"

#include <glm/geometric.hpp>

#include <algorithm>

#include "../fiber/joint_math.hpp"

namespace anemone::detail {

template <SolverMode kMode, class Real>
void resolveContacts(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
                     FiberStateT<Real>& state, const Obstacles& obstacles) {
    constexpr int kLanes = kLanesOf<Real>;
    FiberStateT<Real>& s = state;
    const int nodeCount = block.nodeCount;
    for (int lane = 0; lane < kLanes; ++lane) {
        const std::size_t laneIndex = block.laneBase + static_cast<std::size_t>(lane);
        const int end = std::min(nodeCount, s.brokenAt[laneIndex]);
        auto slotOf = [&](int node) {
            return block.base + static_cast<std::size_t>(node) * kLanes +
                   static_cast<std::size_t>(lane);
        };
        auto modelSlotOf = [&](int node) {
            return block.modelBase + static_cast<std::size_t>(node) * kLanes +
                   static_cast<std::size_t>(lane);
        };
        const Vec3 root{s.rootX[laneIndex], s.rootY[laneIndex], s.rootZ[laneIndex]};
        auto position = [&](std::size_t slot) {
            return Vec3{s.posX[slot], s.posY[slot], s.posZ[slot]};
        };
        Vec3 outward;
        int first = -1;
        for (int node = 1; node < end && first < 0; ++node) {
            if (obstacles.signedDistance(root + position(slotOf(node)), outward) < 0.0)
                first = node;
        }
        if (first < 0) continue;
        const std::size_t start = slotOf(first - 1);
        Vec3 p = position(start);  // relative to the root, as stored
        Rotation<Real> frame{s.frameW[start], s.frameX[start], s.frameY[start], s.frameZ[start]};
        for (int node = first; node < end; ++node) {
            const std::size_t slot = slotOf(node), modelSlot = modelSlotOf(node);
            const Vec3 rest{model.restX[modelSlot], model.restY[modelSlot], model.restZ[modelSlot]};
            const double length = model.length[modelSlot];
            Real ex = s.localX[slot], ey = s.localY[slot], ez = s.localZ[slot];
            Real rdx, rdy, rdz;
            rotate(frame.w, frame.x, frame.y, frame.z, ex, ey, ez, rdx, rdy, rdz);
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
                rotate(frame.w, -frame.x, -frame.y, -frame.z, static_cast<Real>(d.x),
                       static_cast<Real>(d.y), static_cast<Real>(d.z), lx, ly, lz);
                Vec3 e{lx, ly, lz};
                const double along = glm::dot(e, rest);
                if (along < -0.985) e = e + (-0.985 - along) * rest;
                e = glm::normalize(e);
                ex = s.localX[slot] = static_cast<Real>(e.x);
                ey = s.localY[slot] = static_cast<Real>(e.y);
                ez = s.localZ[slot] = static_cast<Real>(e.z);
                rotate(frame.w, frame.x, frame.y, frame.z, ex, ey, ez, rdx, rdy, rdz);
                q = p + length * Vec3{rdx, rdy, rdz};
                if constexpr (kMode == SolverMode::Dynamic) {
                    // Past 90 degrees the joint is held saturated in the contact's direction;
                    // the next pass's contacts turn it on.
                    const Vec3 t = springElongation(Vec3{ex, ey, ez}, rest);
                    s.tanX[slot] = static_cast<Real>(t.x);
                    s.tanY[slot] = static_cast<Real>(t.y);
                    s.tanZ[slot] = static_cast<Real>(t.z);
                    s.rateX[slot] = s.rateY[slot] = s.rateZ[slot] = Real(0);
                }
            }
            frame = advanceFrame(frame, model.restX[modelSlot], model.restY[modelSlot],
                                 model.restZ[modelSlot], ex, ey, ez);
            storeNode(s, slot, q, frame);
            p = q;
        }
    }
}

#define ANEMONE_INSTANTIATE(kMode, Real)                                                     \
    template void resolveContacts<kMode, Real>(const FiberBlockT<kLanesOf<Real>>&,           \
                                               const FiberModelT<Real>&, FiberStateT<Real>&, \
                                               const Obstacles&);
ANEMONE_INSTANTIATE(SolverMode::Paper, double)
ANEMONE_INSTANTIATE(SolverMode::Paper, float)
ANEMONE_INSTANTIATE(SolverMode::Dynamic, double)
ANEMONE_INSTANTIATE(SolverMode::Dynamic, float)
#undef ANEMONE_INSTANTIATE

}  // namespace anemone::detail
