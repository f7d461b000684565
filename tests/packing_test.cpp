// Packing (src/fiber/packing.cpp): blocks of identical fibers share one model slice, and sharing
// changes no result.
#include <anemone/anemone.hpp>

#include <gtest/gtest.h>

#include "fiber/fiber_blocks.hpp"
#include "test_scenes.hpp"

namespace anemone {
namespace {

FiberDesc blade(Vec3 root, double height) {
    FiberDesc f;
    f.restNodes = straightNodes(root, {0, 0, 1}, 10, height / 9);
    f.radii = geometricRadii(10, 0.003, 0.93);
    f.stiffness = 2e4;
    return f;
}

template <class Real>
void expectSharedSlices() {
    std::vector<FiberDesc> fibers;
    for (int i = 0; i < 64; ++i) fibers.push_back(blade({0.05 * i, 0, 0}, 0.3));   // identical
    for (int i = 0; i < 16; ++i) fibers.push_back(blade({0.05 * i, 1, 0}, 0.31));  // another
    detail::Packing<Real> packing;
    detail::pack(std::span<const FiberDesc>(fibers), 1025.0, packing);
    constexpr std::size_t kLanes = detail::Packing<Real>::kLanes;
    const std::size_t blocks = packing.model.blocks.size();
    EXPECT_EQ(blocks, 80 / kLanes);
    // Two distinct slices of 10 nodes x kLanes, whatever the number of blocks.
    EXPECT_EQ(packing.model.length.size(), 2 * 10 * kLanes);
    EXPECT_EQ(packing.state.posX.size(), blocks * 10 * kLanes);
    EXPECT_EQ(packing.model.blocks.front().modelBase, 0u);
    EXPECT_EQ(packing.model.blocks.back().modelBase, 10 * kLanes);
}

TEST(Packing, IdenticalFibersShareOneModelSliceInBothPrecisions) {
    expectSharedSlices<double>();
    expectSharedSlices<float>();
}

// A fiber among 63 identical ones (shared slices) moves exactly as it does alone.
TEST(Packing, SharingChangesNoResult) {
    for (Precision precision : {Precision::Double, Precision::Single}) {
        WorldDesc many, alone;
        many.settings.solver.precision = alone.settings.solver.precision = precision;
        for (int i = 0; i < 64; ++i) many.fibers.push_back(blade({0.5, 0.25, 0}, 0.3));
        alone.fibers.push_back(blade({0.5, 0.25, 0}, 0.3));
        for (WorldDesc* d : {&many, &alone}) {
            d->field.singularities.push_back(test::current({1, 0.2, 0}, 0.15));
            d->field.singularities.push_back(
                test::local(SingularityKind::Source, {0.3, 0.2, 0.2}, 2e-3, 0.5));
        }
        World a(many), b(alone);
        for (int k = 0; k < 30; ++k) {
            a.step();
            b.step();
        }
        for (FiberId f : {FiberId{0}, FiberId{37}, FiberId{63}}) {
            for (int i = 0; i < 10; ++i) {
                EXPECT_EQ(a.nodePosition(f, i), b.nodePosition(0, i))
                    << "fiber " << f << " node " << i << " precision " << int(precision);
            }
        }
        EXPECT_GT(glm::length(b.nodePosition(0, 9) - alone.fibers[0].restNodes[9]), 1e-3);
    }
}

}  // namespace
}  // namespace anemone
