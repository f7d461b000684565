// Scene files: every shipped scene loads cleanly; every kind of bad file is rejected with a
// message that names the place, the bad value and what is allowed.
#include <anemone/scene.hpp>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace anemone {
namespace {

const std::filesystem::path kSource = ANEMONE_SOURCE_DIR;

std::string allMessages(const SceneLoadResult& r) {
    std::string out;
    for (const Diagnostic& d : r.diagnostics) out += d.format() + "\n";
    return out;
}

TEST(Scene, EveryShippedSceneLoadsWithoutDiagnostics) {
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kSource / "scenes")) {
        if (entry.path().extension() != ".toml") continue;
        ++count;
        const SceneLoadResult r = loadSceneFile(entry.path());
        EXPECT_TRUE(r.scene.has_value()) << allMessages(r);
        EXPECT_TRUE(r.diagnostics.empty()) << allMessages(r);
    }
    EXPECT_GE(count, 6);
}

TEST(Scene, Figure12SceneHasThePapersFiber) {
    const SceneLoadResult r = loadSceneFile(kSource / "scenes/fig12-source.toml");
    ASSERT_TRUE(r.scene) << allMessages(r);
    const FiberDesc& f = r.scene->world.fibers.at(0);
    EXPECT_EQ(f.restNodes.size(), 22u);
    EXPECT_DOUBLE_EQ(f.radii.front(), 4.0);
    EXPECT_NEAR(f.radii.back(), 4.0 * std::pow(0.94, 21),
                1e-12);  // about 1.09 (docs/paper-map.md#figure-12-fiber)
    EXPECT_NEAR(f.radii.back(), 1.09, 1e-3);
    EXPECT_EQ(r.scene->world.field.singularities.at(0).phi.at(0.0), 10000.0);
    EXPECT_EQ(r.scene->world.settings.fluid.density, 1000.0);
}

TEST(Scene, ReadsEveryKindOfValue) {
    const char* text = R"(
[scene]
name = "all"
duration = 4.5
[fluid]
density = 1025
viscosity = 1.2e-3
drag = "quadratic"
[solver]
time_step = 0.02
relaxation = 0.25
iterations = 3
[[fiber_grid]]
count = [3, 2]
spacing = [0.1, 0.2]
center = [1, 2, 0]
node_count = 5
segment_length = 0.05
radius = { base = 0.01, tip = 0.005 }
stiffness = 3e5
exponent = 2.5
[[carrier]]
name = "fish"
path = { keys = [[0, 0, 0, 1], [2, 1, 0, 1], [4, 0, 0, 1]], interpolation = "smooth", ends = "loop" }
up = [0, 0, 1]
[[singularity]]
kind = "whirlwind"
carrier = "fish"
position = [0.1, 0, 0]
axis = [0, 0, 1]
phi = { keys = [[0, 1], [1, -1]], interpolation = "step" }
phi_max = 0.5
[[singularity]]
kind = "directional"
direction = [1, 0, 0]
phi = 0.2
waves = [{ amplitude = 0.1, wavelength = 3, period = 5, direction = [1, 1, 0], phase = 0.5 }]
altitude = { reference = 0.0, gain = 0.5 }
sway = { axis = [0, 0, 1], amplitude = 0.2, period = 7 }
)";
    const SceneLoadResult r = parseScene(text, "all.toml");
    ASSERT_TRUE(r.scene) << allMessages(r);
    EXPECT_TRUE(r.diagnostics.empty()) << allMessages(r);
    const Scene& s = *r.scene;
    EXPECT_EQ(s.name, "all");
    EXPECT_EQ(s.duration, 4.5);
    EXPECT_EQ(s.world.settings.fluid.drag, DragModel::Quadratic);
    EXPECT_EQ(s.world.settings.solver.iterations, 3);
    EXPECT_EQ(s.world.fibers.size(), 6u);
    EXPECT_DOUBLE_EQ(s.world.fibers[0].radii.back(), 0.005);
    EXPECT_EQ(s.world.field.singularities[0].carrier, 0);
    EXPECT_EQ(s.world.field.singularities[0].phi.at(0.5), 1.0);
    EXPECT_EQ(s.world.field.singularities[1].waves.size(), 1u);
    EXPECT_EQ(s.world.field.singularities[1].sway.period, 7.0);
    EXPECT_EQ(s.world.field.carriers[0].path.extrapolation(), Extrapolation::Loop);
}

struct BadFile {
    const char* file;
    int line;
    int column;
    const char* keyPath;
    const char* expected;  // a part of the message
};

void PrintTo(const BadFile& bad, std::ostream* os) {
    *os << bad.file;
}

class BadScene : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadScene, IsRejectedWithAClearMessage) {
    const BadFile& bad = GetParam();
    const SceneLoadResult r = loadSceneFile(kSource / "tests/data/bad" / bad.file);
    const bool rejected = r.hasErrors() || r.hasUnknownKeys();
    EXPECT_TRUE(rejected) << bad.file;
    ASSERT_FALSE(r.diagnostics.empty()) << bad.file;
    const Diagnostic& d = r.diagnostics.front();
    const std::string text = d.format();
    EXPECT_NE(text.find(bad.expected), std::string::npos) << text;
    EXPECT_NE(d.file.find(bad.file), std::string::npos) << text;
    EXPECT_EQ(d.line, bad.line) << text;
    if (bad.column > 0) {
        EXPECT_EQ(d.column, bad.column) << text;
    }
    EXPECT_EQ(d.keyPath, bad.keyPath) << text;
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadScene,
    ::testing::Values(
        BadFile{"syntax-error.toml", 2, 0, "", "not valid TOML"},
        BadFile{"truncated.toml", 18, 0, "",
                "not valid TOML: Error while parsing key-value pair: encountered end-of-file"},
        BadFile{"unknown-key.toml", 2, 1, "fluid.densty", "did you mean 'density'?"},
        BadFile{"wrong-type.toml", 3, 10, "fiber[0].radius",
                "expected a number > 0 (m), got the string \"thick\""},
        BadFile{"negative-radius.toml", 3, 16, "fiber[0].radii[1]",
                "-0.005 is out of range; expected a number > 0 (m)"},
        BadFile{"zero-segment.toml", 2, 32, "fiber[0].nodes[2]",
                "segment 2 would have zero length"},
        BadFile{"nan.toml", 4, 7, "singularity[0].phi", "nan is not allowed"},
        BadFile{"missing-required.toml", 1, 1, "singularity[0].phi", "missing required key 'phi'"},
        BadFile{"unknown-carrier.toml", 7, 11, "singularity[0].carrier",
                "no carrier named \"tangg\" (did you mean \"tang\"?)"},
        BadFile{"unknown-kind.toml", 2, 8, "singularity[0].kind",
                "\"sorce\" is not allowed; expected one of \"source\""},
        BadFile{"keys-out-of-order.toml", 3, 46, "carrier[0].path.keys[2][0]",
                "keys must be in strictly increasing time order"},
        BadFile{"table-not-array.toml", 1, 1, "fiber", "write each as [[fiber]]"},
        BadFile{"binary-garbage.toml", 1, 0, "", "not valid TOML"},
        BadFile{"huge-number.toml", 2, 0, "", "not valid TOML"},
        BadFile{"zero-direction.toml", 3, 13, "singularity[0].direction", "must not be [0, 0, 0]"},
        BadFile{"too-few-nodes.toml", 2, 9, "fiber[0].nodes",
                "expected an array of 2 to 100000 node positions"},
        BadFile{"radius-count.toml", 3, 9, "fiber[0].radii",
                "expected an array of 3 radii (one per node, m), got 2 values"},
        BadFile{"out-of-range-relaxation.toml", 2, 14, "solver.relaxation",
                "1.5 is out of range; expected a number > 0 and <= 1"},
        BadFile{"negative-skin-friction.toml", 2, 17, "fluid.skin_friction",
                "-0.01 is out of range; expected a number >= 0 and <= 1"},
        BadFile{"unknown-drag-direction.toml", 2, 18, "fluid.drag_direction",
                "\"sideways\" is not allowed; expected one of \"auto\", \"flow\", \"normal\""},
        BadFile{"zero-roughness.toml", 2, 13, "seabed.roughness",
                "0 is out of range; expected a number > 0 (m)"},
        BadFile{"roughness-above-layer.toml", 3, 13, "seabed.roughness",
                "is not below the boundary layer's height (layer_height = 0.2 m); make it smaller"},
        BadFile{"negative-wall-layer.toml", 2, 14, "seabed.wall_layer",
                "-0.01 is out of range; expected a number > 0 (m)"},
        BadFile{"zero-column-size.toml", 2, 15, "canopy.column_size",
                "0 is out of range; expected a number > 0 (m)"},
        BadFile{"negative-canopy-drag.toml", 2, 15, "canopy.canopy_drag",
                "-1 is out of range; expected a number > 0"},
        BadFile{"canopy-over-budget.toml", 5, 15, "canopy.column_size",
                "a canopy of 1e-05 m columns over this terrain has 1.6e+11 of them (more than the "
                "100000000 a canopy may have); make column_size larger"},
        BadFile{"deep-nesting.toml", 1, 69, "", "nest more than 64 levels deep"},
        BadFile{"collapsed-segments.toml", 2, 1, "fiber_grid[0]",
                "fiber 0 of this table: segment 1 (nodes 0 and 1) has zero length"},
        BadFile{"unknown-species.toml", 2, 11, "anemone[0].species",
                "\"actinia-fragaria\" is not allowed; expected one of \"actinia-fragacea\""}),
    [](const ::testing::TestParamInfo<BadFile>& param) {
        std::string name = param.param.file;
        name = name.substr(0, name.find('.'));
        for (char& c : name) {
            if (c == '-') c = '_';
        }
        return name;
    });

TEST(Scene, AMissingFileAndATooLargeFileAreRejected) {
    const SceneLoadResult missing = loadSceneFile("/nonexistent/scene.toml");
    ASSERT_EQ(missing.diagnostics.size(), 1u);
    EXPECT_NE(missing.diagnostics[0].format().find("does not exist (looked for "),
              std::string::npos);

    const auto big = std::filesystem::temp_directory_path() / "anemone-too-large.toml";
    { std::ofstream(big) << "# big\n"; }
    std::filesystem::resize_file(big, kMaxSceneFileBytes + 1);  // sparse: cheap
    const SceneLoadResult large = loadSceneFile(big);
    std::filesystem::remove(big);
    ASSERT_EQ(large.diagnostics.size(), 1u);
    EXPECT_NE(large.diagnostics[0].format().find("at most"), std::string::npos);
}

TEST(Scene, AFailedReferenceOrKindDoesNotCascadeIntoMoreMessages) {
    // The carrier named does not exist: no second error about the missing position.
    const SceneLoadResult carrier = loadSceneFile(kSource / "tests/data/bad/unknown-carrier.toml");
    EXPECT_EQ(carrier.diagnostics.size(), 1u) << allMessages(carrier);
    // The kind is misspelt: the keys of that kind are not reported as unknown.
    const SceneLoadResult kind = loadSceneFile(kSource / "tests/data/bad/unknown-kind.toml");
    EXPECT_EQ(kind.diagnostics.size(), 1u) << allMessages(kind);
}

TEST(Scene, AllErrorsOfAFileAreReportedAtOnce) {
    const char* text = R"(
[[fiber]]
nodes = [[0, 0, 0], [0, 0, 1]]
radius = -1
stiffness = 0
[solver]
time_step = -0.05
)";
    const SceneLoadResult r = parseScene(text, "many.toml");
    EXPECT_FALSE(r.scene.has_value());
    EXPECT_EQ(r.diagnostics.size(), 3u) << allMessages(r);
}

TEST(Scene, UnknownKeysOnlyWarnButAreFlagged) {
    const SceneLoadResult r = parseScene("[solver]\nrelaxtion = 0.5\n", "typo.toml");
    EXPECT_TRUE(r.scene.has_value());
    EXPECT_FALSE(r.hasErrors());
    EXPECT_TRUE(r.hasUnknownKeys());
    EXPECT_NE(allMessages(r).find("typo.toml:2:1: warning: solver.relaxtion: unknown key "
                                  "(ignored); did you mean 'relaxation'?"),
              std::string::npos)
        << allMessages(r);
}

}  // namespace
}  // namespace anemone

namespace anemone {
namespace {

TEST(Import, ObjPolylinesAndAGltfSkinBecomeFibers) {
    const SceneLoadResult r = loadSceneFile(kSource / "tests/data/import/bush.toml");
    ASSERT_TRUE(r.scene) << allMessages(r);
    EXPECT_TRUE(r.diagnostics.empty()) << allMessages(r);
    const auto& fibers = r.scene->world.fibers;
    ASSERT_EQ(fibers.size(), 3u + 2u);  // three OBJ polylines; the armature's trunk and one branch
    EXPECT_EQ(fibers[0].restNodes.size(), 5u);
    EXPECT_EQ(fibers[1].restNodes.size(), 3u);
    EXPECT_EQ(fibers[2].restNodes.size(), 2u);
    EXPECT_EQ(fibers[0].restNodes[4], Vec3(0.03, 0, 0.19));
    EXPECT_DOUBLE_EQ(fibers[0].radii.front(), 0.004);  // the scene's profile
    EXPECT_DOUBLE_EQ(fibers[0].radii.back(), 0.0015);
    // glTF: world transforms of the joints (the armature sits at x = 0.5), radii from extras.
    const FiberDesc& trunk = fibers[3];
    ASSERT_EQ(trunk.restNodes.size(), 4u);  // root, stem, fork, left
    EXPECT_NEAR(glm::length(trunk.restNodes[0] - Vec3(0.5, 0.2, 0.0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(trunk.restNodes[3] - Vec3(0.55, 0.2, 0.28)), 0.0, 1e-12);
    EXPECT_EQ(trunk.radii, (std::vector<double>{0.01, 0.008, 0.006, 0.004}));
    const FiberDesc& branch = fibers[4];
    ASSERT_EQ(branch.restNodes.size(), 2u);  // fork, right
    EXPECT_EQ(branch.anchorFiber, 3);        // rides on the trunk's fork
    EXPECT_EQ(branch.anchorNode, 2);
    EXPECT_NEAR(glm::length(branch.restNodes[1] - Vec3(0.45, 0.2, 0.28)), 0.0, 1e-12);
    World world(r.scene->world);
    world.step();
    EXPECT_LT(world.maxSegmentLengthError(), 1e-12);
}

TEST(Import, AMissingOrUnknownFileIsAnError) {
    SceneLoadResult r =
        parseScene("[[import]]\nfile = \"nope.obj\"\nradius = 0.01\n", "/tmp/scene.toml");
    ASSERT_TRUE(r.hasErrors());
    EXPECT_NE(allMessages(r).find("\"nope.obj\": does not exist (looked for /tmp/nope.obj)"),
              std::string::npos)
        << allMessages(r);
    r = parseScene("[[import]]\nfile = \"plant.fbx\"\nradius = 0.01\n", "/tmp/scene.toml");
    EXPECT_NE(allMessages(r).find("unknown kind of file; expected .obj, .gltf or .glb"),
              std::string::npos)
        << allMessages(r);
}

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// What the viewer saves: edits to the field, solver and camera survive a write and a read, and
// the fibers (written as generators) come back the same.
TEST(Scene, RewrittenSceneKeepsEditsAndEverythingElse) {
    const std::filesystem::path file = kSource / "scenes/fig16-fish-pass.toml";
    const std::string original = readText(file);
    SceneLoadResult first = parseScene(original, file.string());
    ASSERT_TRUE(first.scene);
    Scene edited = *first.scene;
    edited.world.field.singularities[0].kind = SingularityKind::Source;
    edited.world.field.singularities[0].phiMax.set(12.5);
    std::vector<Key<Vec3>> keys(edited.world.field.carriers[0].path.keys().begin(),
                                edited.world.field.carriers[0].path.keys().end());
    for (Key<Vec3>& k : keys) k.value.z += 10.0;
    edited.world.field.carriers[0].path = Track<Vec3>(keys, Interpolation::Smooth);
    edited.world.settings.solver.mode = SolverMode::Dynamic;
    edited.world.settings.solver.relaxation = 0.25;
    SceneCamera camera;
    camera.position = Vec3(1, -200, 50);
    camera.fovDegrees = 33;
    edited.camera = camera;

    std::string error;
    const std::string text = rewriteScene(original, edited, error);
    ASSERT_FALSE(text.empty()) << error;
    SceneLoadResult second = parseScene(text, "rewritten.toml");
    for (const Diagnostic& d : second.diagnostics) ADD_FAILURE() << d.format() << "\n" << text;
    ASSERT_TRUE(second.scene);
    const Scene& back = *second.scene;
    EXPECT_EQ(back.world.field.singularities[0].kind, SingularityKind::Source);
    EXPECT_EQ(back.world.field.singularities[0].phiMax.at(0.0), 12.5);
    EXPECT_EQ(back.world.field.singularities[0].carrier, 0);
    EXPECT_EQ(back.world.field.carriers[0].path.at(2.5),
              edited.world.field.carriers[0].path.at(2.5));
    EXPECT_EQ(back.world.field.carriers[0].look.length,
              first.scene->world.field.carriers[0].look.length);
    EXPECT_EQ(back.world.settings.solver.mode, SolverMode::Dynamic);
    EXPECT_EQ(back.world.settings.solver.relaxation, 0.25);
    ASSERT_TRUE(back.camera);
    EXPECT_EQ(back.camera->position.at(0.0), Vec3(1, -200, 50));
    EXPECT_EQ(back.camera->fovDegrees, 33.0);
    ASSERT_EQ(back.world.fibers.size(), first.scene->world.fibers.size());
    for (std::size_t f = 0; f < back.world.fibers.size(); ++f) {
        EXPECT_EQ(back.world.fibers[f].restNodes, first.scene->world.fibers[f].restNodes);
    }
    const Singularity& current = back.world.field.singularities[1];
    EXPECT_EQ(current.kind, SingularityKind::Directional);
    ASSERT_EQ(current.waves.size(), 1u);
    EXPECT_EQ(current.waves[0].period, 6.0);
}

TEST(Scene, CameraAndFishLooksAreRead) {
    const SceneLoadResult r = parseScene(
        "[camera]\nposition = { keys = [[0, 0, -2, 1], [4, 2, -2, 1]] }\ntarget = [0, 0, 0.5]\n"
        "fov = 30\n[[carrier]]\nname = \"f\"\npath = [0, 0, 1]\nlength = 0.2\n"
        "colour = [1, 0.5, 0]\n",
        "camera.toml");
    ASSERT_TRUE(r.scene) << (r.diagnostics.empty() ? "" : r.diagnostics[0].format());
    ASSERT_TRUE(r.scene->camera);
    EXPECT_EQ(r.scene->camera->position.at(2.0), Vec3(1, -2, 1));
    EXPECT_EQ(r.scene->camera->target.at(0.0), Vec3(0, 0, 0.5));
    EXPECT_EQ(r.scene->camera->fovDegrees, 30.0);
    EXPECT_EQ(r.scene->world.field.carriers[0].look.length, 0.2);
    EXPECT_EQ(r.scene->world.field.carriers[0].look.bodyColour, (Colour{1.0f, 0.5f, 0.0f}));
    const SceneLoadResult bad = parseScene("[camera]\nfov = 200\n", "bad-camera.toml");
    ASSERT_FALSE(bad.scene);
    EXPECT_NE(bad.diagnostics[0].format().find("bad-camera.toml:2"), std::string::npos)
        << bad.diagnostics[0].format();
}

}  // namespace
}  // namespace anemone
