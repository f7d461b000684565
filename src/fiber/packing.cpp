// Packing: fibers into blocks of lanes, in either precision (fiber_blocks.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include "fiber_blocks.hpp"

namespace anemone::detail {

template <class Real>
std::size_t Packing<Real>::slot(FiberId fiber, int node) const {
    const LaneSlot& s = slots.at(fiber);
    const auto& b = model.blocks[s.block];
    if (node < 0 || node >= b.nodeCount) throw std::out_of_range("node index out of range");
    return b.base + static_cast<std::size_t>(node) * kLanes + static_cast<std::size_t>(s.lane);
}

namespace {

// The model's per-node arrays, in the order a block's slice is compared and copied.
template <class Real>
std::array<LaneArray<Real>*, 10> perNodeArrays(FiberModelT<Real>& m) {
    return {&m.restX,  &m.restY,          &m.restZ,    &m.length,      &m.inverseLength,
            &m.radius, &m.bendCompliance, &m.dragArea, &m.buoyantMass, &m.nodeMass};
}

// Blocks whose model slices are equal, value for value, keep one copy: the model arrays then
// hold one slice per distinct block (a meadow of identical blades: one), so a step streams only
// the state and the shared slice stays in cache.
template <class Real>
void shareIdenticalBlocks(FiberModelT<Real>& model) {
    constexpr int kLanes = FiberModelT<Real>::kLanes;
    auto arrays = perNodeArrays(model);
    std::array<LaneArray<Real>, 10> shared;
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> byHash;  // hash -> modelBases
    for (auto& block : model.blocks) {
        const std::size_t size = static_cast<std::size_t>(block.nodeCount) * kLanes;
        std::uint64_t hash = 1469598103934665603ull ^ size;  // FNV-1a over the slice's bits
        for (const LaneArray<Real>* a : arrays) {
            for (std::size_t k = 0; k < size; ++k) {
                // memcpy, not std::bit_cast: emscripten 3.1.6's libc++ has no bit_cast.
                std::conditional_t<sizeof(Real) == 8, std::uint64_t, std::uint32_t> bits;
                std::memcpy(&bits, &(*a)[block.base + k], sizeof bits);
                hash ^= bits;
                hash *= 1099511628211ull;
            }
        }
        auto equalTo = [&](std::size_t candidate) {
            for (std::size_t a = 0; a < arrays.size(); ++a) {
                if (!std::equal(arrays[a]->begin() + std::ptrdiff_t(block.base),
                                arrays[a]->begin() + std::ptrdiff_t(block.base + size),
                                shared[a].begin() + std::ptrdiff_t(candidate)))
                    return false;
            }
            return true;
        };
        std::vector<std::size_t>& candidates = byHash[hash];
        const auto found = std::find_if(candidates.begin(), candidates.end(), [&](std::size_t c) {
            return c + size <= shared[0].size() && equalTo(c);
        });
        if (found != candidates.end()) {
            block.modelBase = *found;
            continue;
        }
        block.modelBase = shared[0].size();
        candidates.push_back(block.modelBase);
        for (std::size_t a = 0; a < arrays.size(); ++a) {
            shared[a].insert(shared[a].end(), arrays[a]->begin() + std::ptrdiff_t(block.base),
                             arrays[a]->begin() + std::ptrdiff_t(block.base + size));
        }
    }
    for (std::size_t a = 0; a < arrays.size(); ++a) {
        shared[a].shrink_to_fit();
        arrays[a]->swap(shared[a]);
    }
}

// What the beam law needs of a fiber's section and its nodes' share of the fiber
// (docs/validation.md#discretisation): loads and masses are lumped at the nodes by half of each
// neighbouring segment, and joint i (at node i-1) is a rotational spring E I / l over the length
// l it stands for, half a segment at the clamped root.
struct BeamSection {
    double area, secondMoment;  ///< m^2, m^4
};
BeamSection beamSection(const FiberDesc& f, double radius) {
    if (f.thickness > 0.0) {
        const double width = 2.0 * radius, t = f.thickness;
        return {width * t, width * t * t * t / 12.0};
    }
    return {std::numbers::pi * radius * radius, std::numbers::pi * std::pow(radius, 4) / 4.0};
}
double segmentLength(const FiberDesc& f, std::size_t segment) {
    return glm::length(f.restNodes[segment] - f.restNodes[segment - 1]);
}
// The length of fiber a node carries the loads and the mass of.
double lumpedLength(const FiberDesc& f, std::size_t node) {
    const std::size_t top = f.restNodes.size() - 1;
    const double below = node > 0 ? segmentLength(f, node) : 0.0;
    const double above = node < top ? segmentLength(f, node + 1) : 0.0;
    return 0.5 * (below + above);
}
// l / (E I) of joint i >= 1 (node 0 holds joint 1's), rad per N m.
double beamCompliance(const FiberDesc& f, std::size_t node) {
    const std::size_t joint = std::max<std::size_t>(node, 1);
    const double cell = joint == 1 ? 0.5 * segmentLength(f, 1)
                                   : 0.5 * (segmentLength(f, joint - 1) + segmentLength(f, joint));
    return cell / (f.youngModulus * beamSection(f, f.radii[joint - 1]).secondMoment);
}

}  // namespace

template <class Real>
void pack(std::span<const FiberDesc> fibers, double density, BendingLaw bending,
          Packing<Real>& out) {
    constexpr int kLanes = Packing<Real>::kLanes;
    using Model = FiberModelT<Real>;
    auto real = [](double v) { return static_cast<Real>(v); };
    // A quantity the solver divides by, rounded into Real's normal range: in float a very soft or
    // very thin fiber's k L (1e-45 N, say) would round to 0 and 0 / 0 would poison the joint.
    // At the smallest normal number such a joint is already fully bent by any force, which is
    // what the exact value would give.
    auto inRange = [](double v) {
        return std::clamp(v, double(std::numeric_limits<Real>::min()),
                          double(std::numeric_limits<Real>::max()));
    };
    auto positive = [&](double v) { return static_cast<Real>(inRange(v)); };
    // The solver multiplies by the reciprocals of lengths and of k L: 1 / positive(v), which
    // stays in Real's normal range too.
    auto reciprocal = [&](double v) { return positive(1.0 / inRange(v)); };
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

    Model& model = out.model;
    FiberStateT<Real>& state = out.state;
    model = {};
    out.slots.assign(fibers.size(), {});
    std::size_t slotCount = 0;
    for (std::size_t k = 0; k < order.size();) {
        FiberBlockT<kLanes> block;
        block.nodeCount = static_cast<int>(fibers[order[k]].restNodes.size());
        block.level = level[order[k]];
        block.interpolated = !fibers[order[k]].guides.empty();
        block.base = block.modelBase = slotCount;
        block.laneBase = model.blocks.size() * kLanes;
        while (k < order.size() && block.activeLanes < kLanes && level[order[k]] == block.level &&
               fibers[order[k]].guides.empty() != block.interpolated &&
               static_cast<int>(fibers[order[k]].restNodes.size()) == block.nodeCount) {
            out.slots[order[k]] = {static_cast<std::uint32_t>(model.blocks.size()),
                                   block.activeLanes};
            block.fibers[static_cast<std::size_t>(block.activeLanes++)] = order[k++];
        }
        slotCount += static_cast<std::size_t>(block.nodeCount) * kLanes;
        model.blocks.push_back(block);
    }
    const std::size_t laneCount = model.blocks.size() * kLanes;

    for (LaneArray<Real>* v : perNodeArrays(model)) v->assign(slotCount, Real(0));
    for (auto* v : {&model.anchorOffsetX, &model.anchorOffsetY, &model.anchorOffsetZ,
                    &model.breakingForceSquared, &model.span}) {
        v->assign(laneCount, Real(0));
    }
    model.anchorSlot.assign(laneCount, -1);
    model.anchorLane.assign(laneCount, -1);
    // The guide tables exist only where some fiber is interpolated (figure 18).
    const bool guided = std::any_of(fibers.begin(), fibers.end(),
                                    [](const FiberDesc& f) { return !f.guides.empty(); });
    const std::size_t guideEntries = guided ? laneCount * Model::kGuides : 0;
    model.guideSlot.assign(guideEntries, 0);
    model.guideModelSlot.assign(guideEntries, 0);
    model.guideWeight.assign(guideEntries, Real(0));
    out.maxLevel = 0;
    for (const auto& block : model.blocks) out.maxLevel = std::max(out.maxLevel, block.level);
    state = {};
    for (auto* v : {&state.posX, &state.posY, &state.posZ, &state.localX, &state.localY,
                    &state.localZ, &state.frameW, &state.frameX, &state.frameY, &state.frameZ,
                    &state.externalX, &state.externalY, &state.externalZ, &state.moment}) {
        v->assign(slotCount, Real(0));
    }
    for (auto* v : {&state.rootForceX, &state.rootForceY, &state.rootForceZ, &state.rootX,
                    &state.rootY, &state.rootZ, &state.rootQw, &state.rootQx, &state.rootQy,
                    &state.rootQz, &state.rootAxisX, &state.rootAxisY, &state.rootAxisZ}) {
        v->assign(laneCount, Real(0));
    }
    state.brokenAt.assign(laneCount, 0);
    state.newBreak.assign(laneCount, -1);
    state.clampHits.assign(laneCount, 0);
    state.guardHits.assign(laneCount, 0);
    state.flipHits.assign(laneCount, 0);
    state.relaxationScale.assign(laneCount, Real(1));
    state.relaxationCeiling.assign(laneCount, Real(1));
    for (auto* v : {&state.tipMoveX, &state.tipMoveY, &state.tipMoveZ, &state.tipReversed})
        v->assign(laneCount, Real(0));

    for (const auto& block : model.blocks) {
        for (int lane = 0; lane < kLanes; ++lane) {
            // Padding lanes repeat lane 0's fiber; their results are never read.
            const FiberDesc& f =
                fibers[block.fibers[static_cast<std::size_t>(lane < block.activeLanes ? lane : 0)]];
            const std::size_t laneIndex = block.laneBase + static_cast<std::size_t>(lane);
            state.rootX[laneIndex] = real(f.restNodes[0].x);
            state.rootY[laneIndex] = real(f.restNodes[0].y);
            state.rootZ[laneIndex] = real(f.restNodes[0].z);
            state.rootQw[laneIndex] = Real(1);  // at rest every frame is the world's
            double weightSum = 0.0;
            for (double wgt : f.guideWeights) weightSum += wgt;
            for (std::size_t k = 0; k < f.guides.size() && lane < block.activeLanes; ++k) {
                const std::size_t at = laneIndex * Model::kGuides + k;
                model.guideSlot[at] = static_cast<std::int64_t>(out.slot(f.guides[k], 0));
                model.guideWeight[at] = real(f.guideWeights[k] / weightSum);
            }
            if (f.anchorFiber >= 0) {
                const auto anchor = static_cast<FiberId>(f.anchorFiber);
                const FiberDesc& parent = fibers[anchor];
                const int node = f.anchorNode >= 0 ? f.anchorNode
                                                   : static_cast<int>(parent.restNodes.size()) - 1;
                const Vec3 offset =
                    f.restNodes[0] - parent.restNodes[static_cast<std::size_t>(node)];
                model.anchorSlot[laneIndex] = static_cast<std::int64_t>(out.slot(anchor, node));
                model.anchorLane[laneIndex] = static_cast<std::int64_t>(out.lane(anchor));
                model.anchorOffsetX[laneIndex] = real(offset.x);
                model.anchorOffsetY[laneIndex] = real(offset.y);
                model.anchorOffsetZ[laneIndex] = real(offset.z);
            }
            model.breakingForceSquared[laneIndex] = real(f.breakingForce * f.breakingForce);
            double span = 0.0;
            for (std::size_t i = 1; i < f.restNodes.size(); ++i)
                span += glm::length(f.restNodes[i] - f.restNodes[i - 1]);
            model.span[laneIndex] = positive(span);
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
                model.restX[o] = real(rest.x);
                model.restY[o] = real(rest.y);
                model.restZ[o] = real(rest.z);
                model.length[o] = positive(length);
                model.inverseLength[o] = reciprocal(length);
                model.radius[o] = real(radius);
                // eq. 11: k_i = r_i^n K, segment N_{i-1}N_i uses its upper node's radius
                // (docs/paper-map.md#segment-radius).
                if (bending == BendingLaw::Paper) {
                    model.bendCompliance[o] =
                        reciprocal(std::pow(radius, f.exponent) * f.stiffness * length);
                    model.dragArea[o] = real(0.5 * density * length * radius);  // eq. 9
                    const double volume = std::numbers::pi * radius * radius * length;
                    model.buoyantMass[o] = real((fiberDensity - density) * volume);
                    model.nodeMass[o] =
                        positive((fiberDensity + density) * volume);  // + added mass
                } else {
                    const auto node = static_cast<std::size_t>(i);
                    const double share = lumpedLength(f, node);
                    const double area = beamSection(f, radius).area;
                    model.bendCompliance[o] = positive(beamCompliance(f, node));
                    model.dragArea[o] = real(0.5 * density * share * radius);  // eq. 9 per length
                    model.buoyantMass[o] = real((fiberDensity - density) * area * share);
                    // The added mass of a round section and of a strip across its flat side are
                    // both rho pi r^2 per length.
                    const double addedMass = density * std::numbers::pi * radius * radius * share;
                    model.nodeMass[o] = positive(fiberDensity * area * share + addedMass);
                }
                const Vec3 offset = f.restNodes[static_cast<std::size_t>(i)] - f.restNodes[0];
                state.posX[o] = real(offset.x);
                state.posY[o] = real(offset.y);
                state.posZ[o] = real(offset.z);
                state.localX[o] = real(rest.x);  // at rest every joint sits in its rest direction
                state.localY[o] = real(rest.y);
                state.localZ[o] = real(rest.z);
                state.frameW[o] = Real(1);
                if (i == 0) {
                    state.rootAxisX[laneIndex] = real(rest.x);
                    state.rootAxisY[laneIndex] = real(rest.y);
                    state.rootAxisZ[laneIndex] = real(rest.z);
                }
            }
        }
    }
    shareIdenticalBlocks(model);
    for (const auto& block : model.blocks) {
        for (int lane = 0; lane < block.activeLanes; ++lane) {
            const FiberDesc& f = fibers[block.fibers[static_cast<std::size_t>(lane)]];
            const std::size_t laneIndex = block.laneBase + static_cast<std::size_t>(lane);
            for (std::size_t k = 0; k < f.guides.size(); ++k) {
                const LaneSlot& guide = out.slots[f.guides[k]];
                model.guideModelSlot[laneIndex * Model::kGuides + k] = static_cast<std::int64_t>(
                    model.blocks[guide.block].modelBase + static_cast<std::size_t>(guide.lane));
            }
        }
    }
}

template <class Real>
void jointsToSpringElongations(Packing<Real>& packing) {
    // The dynamic mode's joint state exists only once that mode runs: a paper-mode world never
    // pays its 6 numbers per node.
    FiberStateT<Real>& state = packing.state;
    const FiberModelT<Real>& model = packing.model;
    for (auto* v :
         {&state.tanX, &state.tanY, &state.tanZ, &state.rateX, &state.rateY, &state.rateZ}) {
        v->resize(state.posX.size());
    }
    for (const auto& block : model.blocks) {
        const std::size_t size = static_cast<std::size_t>(block.nodeCount) * Packing<Real>::kLanes;
        for (std::size_t k = 0; k < size; ++k) {
            const std::size_t o = block.base + k, mo = block.modelBase + k;
            const Vec3 t = springElongation({state.localX[o], state.localY[o], state.localZ[o]},
                                            {model.restX[mo], model.restY[mo], model.restZ[mo]});
            state.tanX[o] = static_cast<Real>(t.x);
            state.tanY[o] = static_cast<Real>(t.y);
            state.tanZ[o] = static_cast<Real>(t.z);
            state.rateX[o] = state.rateY[o] = state.rateZ[o] = Real(0);
        }
    }
}

template struct Packing<double>;
template struct Packing<float>;
template void pack(std::span<const FiberDesc>, double, BendingLaw, Packing<double>&);
template void pack(std::span<const FiberDesc>, double, BendingLaw, Packing<float>&);
template void jointsToSpringElongations(Packing<double>&);
template void jointsToSpringElongations(Packing<float>&);

}  // namespace anemone::detail
