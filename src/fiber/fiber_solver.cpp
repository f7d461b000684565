// The solver's entry points: stepBlock picks the build of the pass (block_pass.hpp) for the step's
// instruction set, and the plain build is made here; interpolated blocks.
#include <glm/geometric.hpp>

#include "block_pass.hpp"

namespace anemone::detail {
namespace {

ANEMONE_PASS_BUILD(BaselineBuild, ANEMONE_KERNEL_BASELINE)

template <class Real>
PassFunction<Real> passFor(const SolverConstants& constants, bool breaking) {
    const DragModel drag = constants.fluid->drag;
    const SolverMode mode = constants.solver->mode;
#if ANEMONE_BUILD_AVX512_KERNELS
    if (constants.instructionSet == InstructionSet::Avx512)
        return avx512PassFor<Real>(drag, mode, breaking);
#endif
#if ANEMONE_BUILD_AVX2_KERNELS
    if (constants.instructionSet == InstructionSet::Avx2)
        return avx2PassFor<Real>(drag, mode, breaking);
#endif
    // At or below what the compiler's flags give: the plain build.
    return passOf<BaselineBuild, Real>(drag, mode, breaking);
}

}  // namespace

template <class Real>
void stepBlock(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
               FiberStateT<Real>& state, const SnapshotData& snapshot, double passDuration,
               const SolverConstants& constants) {
    passFor<Real>(constants, model.breakingEnabled)(block, model, state, snapshot, passDuration,
                                                    constants);
}

template <class Real>
void interpolateBlock(const FiberBlockT<kLanesOf<Real>>& block, const FiberModelT<Real>& model,
                      FiberStateT<Real>& state) {
    constexpr int kLanes = kLanesOf<Real>;
    constexpr int kGuides = FiberModelT<Real>::kGuides;
    FiberStateT<Real>& s = state;
    for (int l = 0; l < block.activeLanes; ++l) {
        const std::size_t lane = block.laneBase + static_cast<std::size_t>(l);
        Rotation<Real> frame{s.rootQw[lane], s.rootQx[lane], s.rootQy[lane], s.rootQz[lane]};
        Vec3 p{0, 0, 0};  // relative to the root
        storeNode(s, block.base + static_cast<std::size_t>(l), p, frame);
        for (int i = 1; i < block.nodeCount; ++i) {
            const std::size_t row = static_cast<std::size_t>(i) * kLanes;
            const std::size_t slot = block.base + row + static_cast<std::size_t>(l);
            const std::size_t modelSlot = block.modelBase + row + static_cast<std::size_t>(l);
            Vec3 bend{0, 0, 0};
            for (int g = 0; g < kGuides; ++g) {
                const std::size_t at = lane * kGuides + static_cast<std::size_t>(g);
                const double weight = model.guideWeight[at];
                if (weight == 0.0) continue;
                const auto guide = static_cast<std::size_t>(model.guideSlot[at]) + row;
                const auto guideModel = static_cast<std::size_t>(model.guideModelSlot[at]) + row;
                const Vec3 e{s.localX[guide], s.localY[guide], s.localZ[guide]},
                    r{model.restX[guideModel], model.restY[guideModel], model.restZ[guideModel]};
                bend += weight * springElongation(e, r);
            }
            const Vec3 r{model.restX[modelSlot], model.restY[modelSlot], model.restZ[modelSlot]};
            bend -= glm::dot(bend, r) * r;  // across this fiber's own rest direction
            const Vec3 e = glm::normalize(r + bend);
            const Real ex = static_cast<Real>(e.x), ey = static_cast<Real>(e.y),
                       ez = static_cast<Real>(e.z);
            s.localX[slot] = ex;
            s.localY[slot] = ey;
            s.localZ[slot] = ez;
            Real dx, dy, dz;
            rotate(frame.w, frame.x, frame.y, frame.z, ex, ey, ez, dx, dy, dz);
            p += static_cast<double>(model.length[modelSlot]) * Vec3{dx, dy, dz};
            frame = advanceFrame(frame, model.restX[modelSlot], model.restY[modelSlot],
                                 model.restZ[modelSlot], ex, ey, ez);
            storeNode(s, slot, p, frame);
        }
    }
}

#define ANEMONE_INSTANTIATE(Real)                                                               \
    template void stepBlock<Real>(const FiberBlockT<kLanesOf<Real>>&, const FiberModelT<Real>&, \
                                  FiberStateT<Real>&, const SnapshotData&, double,              \
                                  const SolverConstants&);                                      \
    template void interpolateBlock<Real>(const FiberBlockT<kLanesOf<Real>>&,                    \
                                         const FiberModelT<Real>&, FiberStateT<Real>&);
ANEMONE_INSTANTIATE(double)
ANEMONE_INSTANTIATE(float)
#undef ANEMONE_INSTANTIATE

}  // namespace anemone::detail
