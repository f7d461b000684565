// Saved state and copies (a host scrubs back without simulating from t = 0), the kernels' builds
// per instruction set against the reference, and the enums' name tables.
#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <filesystem>

#include "test_scenes.hpp"

namespace anemone {
namespace {

WorldDesc sceneDesc(const char* name) {
    SceneLoadResult loaded =
        loadSceneFile(std::filesystem::path(ANEMONE_SOURCE_DIR) / "scenes" / name);
    EXPECT_TRUE(loaded.scene) << name;
    return loaded.scene ? loaded.scene->world : WorldDesc{};
}

void expectSameBits(const World& a, const World& b, const char* what) {
    const std::vector<Vec3> pa = test::allPositions(a), pb = test::allPositions(b);
    ASSERT_EQ(pa.size(), pb.size()) << what;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < pa.size(); ++i) differ += pa[i] != pb[i] ? 1 : 0;
    EXPECT_EQ(differ, 0u) << what << ": " << differ << " of " << pa.size() << " nodes differ";
    EXPECT_EQ(a.time(), b.time()) << what;
}

// Restoring a state and stepping on gives the bits of the uninterrupted run, in every mode and
// precision: fig16 (a fish), kelp (dynamic), reef (anchors, guided plants, terrain and rocks).
TEST(SavedState, RestoringGivesTheBitsOfTheUninterruptedRun) {
    for (const char* name : {"fig16-fish-pass.toml", "kelp-sway.toml", "reef.toml"}) {
        for (const Precision precision : enumerators<Precision>()) {
            WorldDesc desc = sceneDesc(name);
            desc.settings.solver.precision = precision;
            World straight(desc), scrubbed(desc);
            for (int k = 0; k < 20; ++k) {
                straight.step();
                scrubbed.step();
            }
            const WorldState saved = scrubbed.saveState();
            EXPECT_DOUBLE_EQ(saved.time(), scrubbed.time());
            EXPECT_GT(saved.bytes(), scrubbed.totalNodeCount() * 20);
            // Wander off: more steps, a switch of mode, then back to the saved time.
            for (int k = 0; k < 15; ++k) scrubbed.step();
            scrubbed.setSolverMode(SolverMode::Dynamic);
            for (int k = 0; k < 5; ++k) scrubbed.step();
            scrubbed.setSolverMode(desc.settings.solver.mode);
            scrubbed.restoreState(saved);
            for (int k = 0; k < 20; ++k) {
                straight.step();
                scrubbed.step();
            }
            expectSameBits(straight, scrubbed, name);
        }
    }
}

TEST(SavedState, ACopyStepsAsTheOriginal) {
    WorldDesc desc = sceneDesc("fig01-fish-over-anemones.toml");
    World original(desc);
    for (int k = 0; k < 10; ++k) original.step();
    World copy(original);
    World assigned;
    assigned = original;
    for (int k = 0; k < 10; ++k) {
        original.step();
        copy.step();
        assigned.step();
    }
    expectSameBits(original, copy, "copy");
    expectSameBits(original, assigned, "assigned");
}

// A state moves to a world with the same fibers and other stiffnesses (the viewer's edits), and
// is refused by a world with other fibers or another precision.
TEST(SavedState, MovesOnlyBetweenWorldsWithTheSameFibers) {
    WorldDesc desc = sceneDesc("fig16-fish-pass.toml");
    World source(desc);
    for (int k = 0; k < 10; ++k) source.step();
    WorldDesc stiffer = desc;
    for (FiberDesc& f : stiffer.fibers) f.stiffness *= 3.0;
    World edited(stiffer);
    edited.restoreState(source.saveState());
    EXPECT_EQ(edited.time(), source.time());
    EXPECT_EQ(edited.nodePosition(0, 5), source.nodePosition(0, 5));
    edited.step();
    source.step();
    EXPECT_NE(edited.nodePosition(0, 5), source.nodePosition(0, 5));  // the edit acts

    WorldDesc fewer = desc;
    fewer.fibers.pop_back();
    World other(fewer);
    EXPECT_THROW(other.restoreState(source.saveState()), std::invalid_argument);
    WorldDesc single = desc;
    single.settings.solver.precision = Precision::Single;
    World inFloat(single);
    EXPECT_THROW(inFloat.restoreState(source.saveState()), std::invalid_argument);
    EXPECT_THROW(source.restoreState(WorldState{}), std::invalid_argument);
}

// The viewer's timeline: scrubbing back to any time and stepping on gives the bits of the
// uninterrupted run, also after the states were thinned to fit the memory cap.
TEST(Timeline, ScrubbingBackGivesTheBitsOfTheUninterruptedRun) {
    const WorldDesc desc = sceneDesc("fig16-fish-pass.toml");
    World scrubbed(desc);
    // A cap of three states' worth, so that recording 4 s thins them (the interval doubles).
    const std::size_t stateBytes = scrubbed.saveState().bytes();
    Timeline timeline(0.5, 3 * stateBytes + stateBytes / 2);
    timeline.record(scrubbed);
    for (int k = 0; k < 80; ++k) {
        scrubbed.step();
        timeline.record(scrubbed);
    }
    EXPECT_LE(timeline.size(), 3u);
    EXPECT_GE(timeline.size(), 2u);
    for (const double target : {3.3, 0.7, 2.05}) {
        ASSERT_TRUE(timeline.restoreBefore(scrubbed, target));
        EXPECT_LE(scrubbed.time(), target + 1e-9);
        World reference(desc);
        while (reference.time() < scrubbed.time() - 1e-9) reference.step();
        while (scrubbed.time() < target - 1e-9) {
            scrubbed.step();
            reference.step();
        }
        expectSameBits(reference, scrubbed, "scrubbed");
    }
    timeline.dropAfter(1.0);
    ASSERT_TRUE(timeline.restoreBefore(scrubbed, 10.0));
    EXPECT_LE(scrubbed.time(), 1.0 + 1e-9);
}

// Every build of the kernels this processor runs gives the bits of the baseline build (the pass is
// compiled without fused multiply-adds, and vector width changes no IEEE result), in both
// precisions and modes, with one thread and with two.
TEST(InstructionSets, EveryBuildGivesTheBitsOfTheBaseline) {
    const InstructionSet best = bestInstructionSet();
    EXPECT_NE(best, InstructionSet::Best);
    int compared = 0;
    for (const SolverMode mode : enumerators<SolverMode>()) {
        for (const Precision precision : enumerators<Precision>()) {
            WorldDesc desc = sceneDesc("fig01-fish-over-anemones.toml");
            desc.settings.solver.mode = mode;
            desc.settings.solver.precision = precision;
            desc.settings.solver.instructionSet = InstructionSet::Baseline;
            World baseline(desc);
            for (int k = 0; k < 30; ++k) baseline.step();
            for (const InstructionSet set : enumerators<InstructionSet>()) {
                if (set == InstructionSet::Best || set > best) continue;
                WorldDesc built = desc;
                built.settings.solver.instructionSet = set;
                built.settings.solver.threads = 2;
                World world(built);
                EXPECT_EQ(world.instructionSet(), std::max(set, compiledInstructionSet()));
                for (int k = 0; k < 30; ++k) world.step();
                expectSameBits(baseline, world, std::string(nameOf(set)).c_str());
                ++compared;
            }
        }
    }
    EXPECT_GE(compared, 4);
}

TEST(InstructionSets, ASetTheProcessorLacksFallsBackToTheBest) {
    WorldDesc desc;
    desc.settings.solver.instructionSet = InstructionSet::Avx512;
    World world(desc);
    EXPECT_LE(world.instructionSet(), bestInstructionSet());
    desc.settings.solver.instructionSet = InstructionSet::Best;
    EXPECT_EQ(World(desc).instructionSet(), bestInstructionSet());
}

// The name tables: every enumerator has a distinct name that parses back to it.
template <class E>
void expectRoundTrip(std::size_t expectedCount) {
    EXPECT_EQ(enumeratorCount<E>(), expectedCount);
    for (const E value : enumerators<E>()) {
        EXPECT_FALSE(nameOf(value).empty());
        EXPECT_EQ(parseName<E>(nameOf(value)), value) << nameOf(value);
    }
    EXPECT_FALSE(parseName<E>("no-such-name").has_value());
}
TEST(EnumNames, EveryEnumeratorHasANameThatParsesBack) {
    expectRoundTrip<SolverMode>(2);
    expectRoundTrip<DragModel>(2);
    expectRoundTrip<Precision>(2);
    expectRoundTrip<InstructionSet>(4);
    expectRoundTrip<SingularityKind>(4);
    expectRoundTrip<Interpolation>(3);
    expectRoundTrip<Extrapolation>(2);
    expectRoundTrip<DragDirection>(3);
    expectRoundTrip<BendingLaw>(2);
    expectRoundTrip<SeabedFlow>(2);
    expectRoundTrip<BoundaryLayer>(2);
    expectRoundTrip<CanopyShelter>(2);
    EXPECT_EQ(choiceList<SolverMode>(), "\"paper\" or \"dynamic\"");
    static_assert(parseName<SolverMode>("dynamic") == SolverMode::Dynamic);
}

}  // namespace
}  // namespace anemone

namespace anemone {
namespace {

// The bulk read gathers chunks of fibers in parallel: every row is still the node it names.
TEST(BulkRead, EveryRowIsItsFibersNode) {
    for (const Precision precision : {Precision::Double, Precision::Single}) {
        WorldDesc desc = builders::paperBenchmark();  // 1,476 fibers: several chunks
        desc.settings.solver.precision = precision;
        desc.settings.solver.threads = 2;
        World world(desc);
        for (int k = 0; k < 5; ++k) world.step();
        std::vector<Vec3> all(world.totalNodeCount());
        world.copyAllNodePositions(all);
        std::size_t row = 0;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            for (int i = 0; i < world.nodeCount(f); ++i, ++row) {
                ASSERT_EQ(all[row], world.nodePosition(f, i)) << f << " " << i;
            }
        }
        EXPECT_EQ(row, all.size());
    }
}

}  // namespace
}  // namespace anemone
