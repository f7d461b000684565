// Packing (src/fiber/packing.cpp): blocks of identical fibers share one model slice, and sharing
// changes no result.
#include <anemone/anemone.hpp>

#include <gtest/gtest.h>

#include <cstdint>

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
    detail::pack(std::span<const FiberDesc>(fibers), 1025.0, BendingLaw::Paper, packing);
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

// Every block's row of an array (kLanes values, 64 bytes) fills exactly one cache line: the
// arrays start on a line, so no row straddles two and neighbouring blocks never share one.
template <class Real>
void expectRowsOnCacheLines() {
    std::vector<FiberDesc> fibers;
    for (int i = 0; i < 40; ++i) fibers.push_back(blade({0.05 * i, 0, 0}, 0.3 + 0.001 * i));
    detail::Packing<Real> packing;
    detail::pack(std::span<const FiberDesc>(fibers), 1025.0, BendingLaw::Paper, packing);
    const auto onLine = [](const auto& array) {
        return reinterpret_cast<std::uintptr_t>(array.data()) % detail::kCacheLine == 0;
    };
    const detail::FiberStateT<Real>& s = packing.state;
    const detail::FiberModelT<Real>& m = packing.model;
    for (const auto* array : {&s.posX, &s.posY, &s.posZ, &s.localX, &s.frameW, &s.moment,
                              &s.rootForceX, &m.length, &m.restX, &m.bendCompliance}) {
        EXPECT_TRUE(onLine(*array));
    }
    EXPECT_TRUE(onLine(s.brokenAt));
    EXPECT_TRUE(onLine(s.guardHits));
    EXPECT_EQ(sizeof(Real) * detail::Packing<Real>::kLanes, detail::kCacheLine);
}

TEST(Packing, EveryBlockRowFillsOneCacheLine) {
    expectRowsOnCacheLines<double>();
    expectRowsOnCacheLines<float>();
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

// An interpolated fiber reads its guide's rest directions from the guide's model slice: with
// slices shared before it (identical blades packed first), a fiber guided by one curved guide of
// weight 1, with the same rest shape, bends exactly as the guide does.
TEST(Packing, AGuidedFiberReadsItsGuidesRestShapeFromTheSharedModel) {
    for (Precision precision : {Precision::Double, Precision::Single}) {
        WorldDesc desc;
        desc.settings.solver.precision = precision;
        for (int i = 0; i < 40; ++i) desc.fibers.push_back(blade({0.05 * i, 0, 0}, 0.3));
        FiberDesc curved = blade({0, 1, 0}, 0.3);
        for (std::size_t i = 1; i < curved.restNodes.size(); ++i) {
            curved.restNodes[i].x += 0.002 * double(i * i);  // a curved rest shape
        }
        desc.fibers.push_back(curved);
        const auto guide = static_cast<FiberId>(desc.fibers.size() - 1);
        FiberDesc guided = curved;
        for (Vec3& p : guided.restNodes) p.y += 0.5;
        guided.guides = {guide};
        guided.guideWeights = {1.0};
        desc.fibers.push_back(guided);
        desc.field.singularities.push_back(test::current({1, 0.4, 0}, 0.2));
        World world(desc);
        for (int k = 0; k < 20; ++k) world.step();
        const auto follower = static_cast<FiberId>(guide + 1);
        for (int i = 0; i < world.nodeCount(guide); ++i) {
            const Vec3 a = world.nodePosition(guide, i) - desc.fibers[guide].restNodes[0];
            const Vec3 b = world.nodePosition(follower, i) - desc.fibers[follower].restNodes[0];
            EXPECT_LT(glm::length(a - b), 1e-5) << "node " << i << " precision " << int(precision);
        }
        EXPECT_GT(glm::length(world.nodePosition(guide, 9) - curved.restNodes[9]), 1e-3);
    }
}

}  // namespace
}  // namespace anemone
