// Key-framed tracks: step, linear and smooth interpolation, clamp and loop ends.
#include <anemone/track.hpp>

#include <gtest/gtest.h>

namespace anemone {
namespace {

Track<double> threeKeys(Interpolation i, Extrapolation e = Extrapolation::Clamp) {
    return Track<double>({{0.0, 0.0}, {1.0, 10.0}, {3.0, 4.0}}, i, e);
}

TEST(Track, ConstantTrack) {
    const Track<double> t(2.5);
    EXPECT_TRUE(t.isConstant());
    EXPECT_EQ(t.at(-100.0), 2.5);
    EXPECT_EQ(t.at(1e9), 2.5);
    EXPECT_EQ(t.derivativeAt(3.0), 0.0);
}

TEST(Track, StepHoldsEachKey) {
    const auto t = threeKeys(Interpolation::Step);
    EXPECT_EQ(t.at(0.5), 0.0);
    EXPECT_EQ(t.at(1.0), 10.0);
    EXPECT_EQ(t.at(2.999), 10.0);
    EXPECT_EQ(t.at(3.0), 4.0);
}

TEST(Track, LinearInterpolatesAndClamps) {
    const auto t = threeKeys(Interpolation::Linear);
    EXPECT_DOUBLE_EQ(t.at(0.25), 2.5);
    EXPECT_DOUBLE_EQ(t.at(2.0), 7.0);
    EXPECT_EQ(t.at(-1.0), 0.0);
    EXPECT_EQ(t.at(10.0), 4.0);
    EXPECT_DOUBLE_EQ(t.derivativeAt(2.0), -3.0);
    EXPECT_EQ(t.derivativeAt(10.0), 0.0);
}

TEST(Track, SmoothPassesThroughKeysWithCatmullRomTangents) {
    const auto t = threeKeys(Interpolation::Smooth);
    EXPECT_DOUBLE_EQ(t.at(0.0), 0.0);
    EXPECT_DOUBLE_EQ(t.at(1.0), 10.0);
    EXPECT_DOUBLE_EQ(t.at(3.0), 4.0);
    // Tangent at key 1: (4 - 0) / (3 - 0) per second.
    EXPECT_NEAR(t.derivativeAt(1.0), 4.0 / 3.0, 1e-12);
    // Continuous first derivative across the key.
    EXPECT_NEAR(t.derivativeAt(1.0 - 1e-7), t.derivativeAt(1.0 + 1e-7), 1e-5);
}

TEST(Track, LoopWrapsWithThePeriodOfItsKeys) {
    const auto t = threeKeys(Interpolation::Linear, Extrapolation::Loop);
    EXPECT_DOUBLE_EQ(t.at(3.25), t.at(0.25));
    EXPECT_DOUBLE_EQ(t.at(-0.75), t.at(2.25));
    EXPECT_DOUBLE_EQ(t.at(30.0 + 2.0), 7.0);
}

TEST(Track, SmoothLoopIsSmoothAcrossTheSeam) {
    // A closed loop: the last key repeats the first.
    const Track<Vec3> t({{0.0, {1, 0, 0}},
                         {1.0, {0, 1, 0}},
                         {2.0, {-1, 0, 0}},
                         {3.0, {0, -1, 0}},
                         {4.0, {1, 0, 0}}},
                        Interpolation::Smooth, Extrapolation::Loop);
    const Vec3 before = t.derivativeAt(4.0 - 1e-7), after = t.derivativeAt(4.0 + 1e-7);
    EXPECT_NEAR(before.y, after.y, 1e-5);
    EXPECT_NEAR(before.x, after.x, 1e-5);
    EXPECT_GT(after.y, 0.5);  // moving on round the loop, not stopping at the seam
}

TEST(Track, KeysOutOfOrderAreSortedAndDuplicatesCollapse) {
    const Track<double> t({{2.0, 20.0}, {0.0, 0.0}, {1.0, 5.0}, {1.0, 10.0}},
                          Interpolation::Linear);
    ASSERT_EQ(t.keys().size(), 3u);
    EXPECT_EQ(t.keys()[1].value, 10.0);  // the last key given for t = 1 wins
    EXPECT_DOUBLE_EQ(t.at(0.5), 5.0);
    EXPECT_DOUBLE_EQ(t.at(1.5), 15.0);
}

TEST(Track, SetReplacesTheTrackByAConstant) {
    auto t = threeKeys(Interpolation::Smooth);
    t.set(42.0);
    EXPECT_EQ(t.at(1.7), 42.0);
}

}  // namespace
}  // namespace anemone
