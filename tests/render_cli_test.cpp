// anemone render, export and view, run as a user runs them: an H.264 video checked by ffprobe,
// PNG frames, a .glb checked by the Khronos glTF validator (npm) and read back, and the viewer
// under Xvfb with a scripted drag of a fish.
#include <anemone/scene.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <gtest/gtest.h>

#include <stb_image.h>
#include <tiny_gltf.h>
#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <iterator>
#include <map>
#include <set>

#include "cli_run.hpp"
#include "scene/gltf_meshopt.hpp"

namespace anemone {
namespace {

std::string shell(const std::string& command, int* exitCode = nullptr) {
    std::string output;
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (pipe == nullptr) return output;
    std::array<char, 4096> buffer{};
    std::size_t n = 0;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
        output.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    if (exitCode) *exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return output;
}

struct Png {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};
Png readPng(const std::filesystem::path& path) {
    Png png;
    int channels = 0;
    std::uint8_t* data = stbi_load(path.string().c_str(), &png.width, &png.height, &channels, 4);
    if (data == nullptr) return png;
    png.rgba.assign(data, data + std::size_t(png.width) * png.height * 4);
    stbi_image_free(data);
    return png;
}

// The marker fish's yellow: red and green well above blue.
double yellowCentreX(const Png& png, int& count) {
    double sum = 0.0;
    count = 0;
    for (int y = 0; y < png.height; ++y) {
        for (int x = 0; x < png.width; ++x) {
            const std::uint8_t* p = png.rgba.data() + 4 * (std::size_t(y) * png.width + x);
            if (p[1] > p[2] + 40 && p[0] > p[2] + 30) {
                sum += x;
                ++count;
            }
        }
    }
    return count > 0 ? sum / count : -1.0;
}

TEST(RenderCli, WritesAnH264VideoWithTheFramesAsked) {
    const auto out = scratch("fig12.mp4");
    const CliRun r = run("render " + scene("fig12-source.toml") + " -o '" + out.string() +
                         "' --frames 12 --size 160x120 --samples 1");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("ms simulate"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("ms draw"), std::string::npos) << r.output;
    const std::string probe = shell(
        "ffprobe -v error -count_frames -show_entries stream=codec_name,width,height,"
        "nb_read_frames -of default=nw=1 '" +
        out.string() + "'");
    EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
    EXPECT_NE(probe.find("width=160"), std::string::npos) << probe;
    EXPECT_NE(probe.find("nb_read_frames=12"), std::string::npos) << probe;
}

TEST(RenderCli, WritesNumberedPngFramesToAFolder) {
    const auto folder = scratch("frames");
    std::filesystem::remove_all(folder);
    const CliRun r = run("render " + scene("fig12-hole.toml") + " -o '" + folder.string() +
                         "' --frames 3 --size 64x48 --samples 1");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const char* name : {"frame_00000.png", "frame_00001.png", "frame_00002.png"}) {
        const Png png = readPng(folder / name);
        EXPECT_EQ(png.width, 64) << name;
        EXPECT_EQ(png.height, 48) << name;
    }
    EXPECT_FALSE(std::filesystem::exists(folder / "frame_00003.png"));
}

TEST(RenderCli, BadArgumentsExitWith2AndWriteNothing) {
    const auto out = scratch("never.png");
    std::filesystem::remove(out);
    for (const std::string& arguments :
         {"render " + scene("fig12-hole.toml") + " -o '" + out.string() + "' --size 10x",
          "render " + scene("fig12-hole.toml") + " -o '" + out.string() + "' --camera 1,2",
          "render " + bad("unknown-key.toml") + " -o '" + out.string() + "'",
          "render " + scene("fig12-hole.toml") + " -o /nonexistent-folder/x.png",
          "export " + scene("fig12-hole.toml") + " -o '" + out.string() + "'"}) {
        const CliRun r = run(arguments);
        EXPECT_EQ(r.exitCode, 2) << arguments << "\n" << r.output;
        EXPECT_FALSE(std::filesystem::exists(out)) << arguments;
    }
}

// The output name reached a shell through ffmpeg's command line; ffmpeg now gets an argument
// vector, so no character of a name means anything but itself.
TEST(RenderCli, FileNamesAreNeverInterpretedByAShell) {
    const auto folder = scratch("shell");
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
    const auto out = folder / "x';touch PWNED;'$(touch PWNED2)`touch PWNED3`.mp4";
    const CliRun r = runArgv({"render", (kSource / "scenes/fig12-hole.toml").string(), "-o",
                              out.string(), "--frames", "2", "--size", "32x32", "--samples", "1"});
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(std::filesystem::is_regular_file(out));
    for (const char* pwned : {"PWNED", "PWNED2", "PWNED3"}) {
        EXPECT_FALSE(std::filesystem::exists(folder / pwned)) << pwned;
        EXPECT_FALSE(std::filesystem::exists(pwned)) << pwned;
    }
    // A name that starts with '-' is not an ffmpeg option either.
    const CliRun dash = runArgv({"render", (kSource / "scenes/fig12-hole.toml").string(), "-o",
                                 (folder / "-y.mp4").string(), "--frames", "2", "--size", "32x32"});
    EXPECT_EQ(dash.exitCode, 0) << dash.output;
    EXPECT_TRUE(std::filesystem::is_regular_file(folder / "-y.mp4"));
}

TEST(RenderCli, NoOutputIsReplacedUntilEveryOutputIsReady) {
    const auto out = scratch("with-poster.png");
    { std::ofstream(out) << "precious"; }
    const CliRun r =
        runArgv({"render", (kSource / "scenes/fig12-hole.toml").string(), "-o", out.string(),
                 "--poster", "/nonexistent-folder/p.png", "--size", "32x32"});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("/nonexistent-folder/p.png: error"), std::string::npos) << r.output;
    std::ifstream in(out);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "precious");
}

TEST(RenderCli, SizesCamerasAndFramebuffersOutOfReachAreBadInput) {
    const std::string file = (kSource / "scenes/fig12-hole.toml").string();
    const auto out = scratch("never-drawn.png");
    std::filesystem::remove(out);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--size", "4294967312x16"},
          {"--camera", "nan,nan,nan:0,0,0"},
          {"--camera", "1e999,0,0:0,0,0"},
          {"--fps", "nan"},
          {"--size", "8192x8192", "--samples", "16"}}) {
        std::vector<std::string> all = {"render", file, "-o", out.string(), "--frames", "1"};
        all.insert(all.end(), args.begin(), args.end());
        const CliRun r = runArgv(all);
        EXPECT_EQ(r.exitCode, 2) << args[0] << " " << args[1] << "\n" << r.output;
        EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
        EXPECT_FALSE(std::filesystem::exists(out)) << args[1];
    }
}

TEST(RenderCli, AnExistingFileIsReplacedOnlyWhenTheRenderSucceeded) {
    const auto out = scratch("kept.png");
    std::ofstream(out) << "precious";
    const CliRun r = run("render " + bad("nan.toml") + " -o '" + out.string() + "'");
    EXPECT_EQ(r.exitCode, 2);
    std::ifstream in(out);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "precious");
}

// The validator report's "totalVertexCount" (std::regex is not used: GCC 12 reports its
// internals as maybe-uninitialised at -O2, GCC bug 105562's kind).
unsigned long long validatorVertexCount(const std::string& report) {
    const std::string key = "\"totalVertexCount\":";
    const std::size_t at = report.find(key);
    return at == std::string::npos ? 0
                                   : std::strtoull(report.c_str() + at + key.size(), nullptr, 10);
}

// Exports a scene to `out` and runs the Khronos validator on it; its report (which must say 0
// errors and 0 warnings).
std::string exportAndValidate(const std::string& sceneFile, const std::filesystem::path& out,
                              const std::string& options) {
    const CliRun r = run("export '" + sceneFile + "' -o '" + out.string() + "' " + options);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    int code = -1;
    const std::string report = shell(
        "node '" + (kSource / "tools/gltf/validate.mjs").string() + "' '" + out.string() + "'",
        &code);
    EXPECT_EQ(code, 0) << "the Khronos validator (npm ci --prefix tools/gltf) said:\n" << report;
    EXPECT_NE(report.find("errors=0 warnings=0"), std::string::npos) << report;
    return report;
}

// The looks a world's fibers have (group and skin): the exporter's skinned meshes, in scenes
// whose looks have at most 1,024 segments each.
std::size_t distinctLooks(const World& world) {
    std::set<std::pair<std::string, int>> looks;
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        looks.insert({world.fiberDesc(f).look.group, int(world.fiberDesc(f).look.skin)});
    }
    return looks.size();
}

// A column with a pattern is textured, and each of its rings has its first vertex twice in the
// export (the texture's seam).
bool texturedColumn(const FiberLook& look) {
    return look.skin == FiberLook::Skin::Column && look.pattern != FiberLook::Pattern::None;
}

// Skin vertices (with the seam's) and joints (one per segment) of every fiber of a world.
std::pair<std::uint64_t, std::uint64_t> fiberSkinCounts(const World& world) {
    std::uint64_t vertices = 0, joints = 0;
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        const FiberLook& look = world.fiberDesc(f).look;
        vertices += skin::skinCounts(look.skin, world.nodeCount(f), 8).vertices;
        if (texturedColumn(look)) vertices += std::uint64_t(world.nodeCount(f));
        joints += std::uint64_t(world.nodeCount(f) - 1);
    }
    return {vertices, joints};
}

// The .glb of a scene with every kind of thing: fibers (tubes, a foot), terrain, a rock, a fish.
TEST(ExportCli, GlbPassesTheKhronosValidatorAndMatchesTheScene) {
    const auto out = scratch("marker.glb");
    const std::string sceneFile = (kSource / "tests/data/render/marker-fish.toml").string();
    const std::string report = exportAndValidate(sceneFile, out, "--duration 1.5");

    // Expected counts from the scene itself.
    SceneLoadResult loaded = loadSceneFile(sceneFile);
    ASSERT_TRUE(loaded.scene);
    World world(loaded.scene->world);
    auto [vertices, joints] = fiberSkinCounts(world);
    const std::uint64_t fishVertices =
        scenery::fishMesh(world.field().carriers[0].look).positions.size();
    EXPECT_EQ(validatorVertexCount(report), vertices + fishVertices) << report;

    // Read back: nodes (a skeleton, its joints and a mesh node per fiber, and the fish), the
    // animation's length.
    tinygltf::TinyGLTF io;
    tinygltf::Model model;
    std::string error, warning;
    ASSERT_TRUE(io.LoadBinaryFromFile(&model, &error, &warning, out.string())) << error;
    // A skeleton node and a mesh node per look (one skinned mesh for all its fibers, up to 1,024
    // joints), + the fish
    // and the root that turns the scene's z up into glTF's y up.
    EXPECT_EQ(model.skins.size(), distinctLooks(world));
    EXPECT_EQ(model.nodes.size(), joints + 2 * model.skins.size() + 2);
    ASSERT_EQ(model.animations.size(), 1u);
    const tinygltf::Accessor& input =
        model.accessors[std::size_t(model.animations[0].samplers[0].input)];
    EXPECT_DOUBLE_EQ(input.minValues[0], 0.0);
    EXPECT_NEAR(input.maxValues[0], 1.5, 1e-6);
    // The fibers stand in the ground: only their joints' rotations move (a segment's joint hangs
    // from the one below at its constant length), and the fish is keyed in both.
    EXPECT_EQ(model.animations[0].channels.size(), joints + 2);
    std::size_t translations = 0;
    for (const tinygltf::AnimationChannel& c : model.animations[0].channels)
        translations += c.target_path == "translation";
    EXPECT_EQ(translations, 1u);
    // 0.5 s keyed at every step, then 10 keys a second: 11 + 10.
    EXPECT_EQ(input.count, 21u);
    const tinygltf::Node& up = model.nodes[std::size_t(model.scenes[0].nodes[0])];
    EXPECT_EQ(up.name, "z_up");
    ASSERT_EQ(up.rotation.size(), 4u);
    EXPECT_NEAR(up.rotation[0], -std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(up.rotation[3], std::sqrt(0.5), 1e-12);
}

// Terrain, a rock, a foot column, tube tentacles, seagrass ribbons and a fish in one file.
TEST(ExportCli, ASeascapeWithEveryKindOfMeshPassesTheValidator) {
    const auto out = scratch("small-reef.glb");
    const std::string sceneFile = (kSource / "tests/data/render/small-reef.toml").string();
    const std::string report = exportAndValidate(sceneFile, out, "--duration 1");

    SceneLoadResult loaded = loadSceneFile(sceneFile);
    ASSERT_TRUE(loaded.scene);
    World world(loaded.scene->world);
    auto [vertices, joints] = fiberSkinCounts(world);
    vertices += scenery::terrainMesh(*world.obstacles().terrain).positions.size() +
                scenery::rockMesh(world.obstacles().rocks[0]).positions.size() +
                scenery::fishMesh(world.field().carriers[0].look).positions.size();
    EXPECT_EQ(validatorVertexCount(report), vertices) << report;
    tinygltf::TinyGLTF io;
    tinygltf::Model model;
    std::string error, warning;
    ASSERT_TRUE(io.LoadBinaryFromFile(&model, &error, &warning, out.string())) << error;
    // + terrain, rock, fish and the z-up root.
    EXPECT_EQ(model.skins.size(), distinctLooks(world));
    EXPECT_EQ(model.nodes.size(), joints + 2 * model.skins.size() + 4);
}

// A node's matrix from its translation, rotation and scale (the exporter writes no `matrix`).
glm::dmat4 nodeMatrix(const tinygltf::Node& node) {
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3) {
        m = glm::translate(
            m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    }
    if (node.rotation.size() == 4) {
        m = m * glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1],
                                          node.rotation[2]));
    }
    if (node.scale.size() == 3) {
        m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    }
    return m;
}

// A glTF's fiber vertices read back by tinygltf and skinned by hand: each vertex's position
// (16-bit or float) through its joints' world matrices and inverse bind matrices, blended by
// WEIGHTS_0, in the scene's own coordinates (below the z-up root). Per fiber, from its first
// joint's name ("fiber_F_..."), in the file's order, which is the skin's. At the rest pose, or
// with every animation channel set to its key `key`.
struct SkinnedFibers {
    std::map<FiberId, std::vector<glm::dvec3>> vertices;
    double quantizationBound = 0.0;  // half a position step on three axes, for the largest group
};

const std::uint8_t* elementOf(const tinygltf::Model& model, int accessor, std::size_t i) {
    const tinygltf::Accessor& a = model.accessors[std::size_t(accessor)];
    const tinygltf::BufferView& v = model.bufferViews[std::size_t(a.bufferView)];
    const std::size_t size = std::size_t(tinygltf::GetComponentSizeInBytes(a.componentType) *
                                         tinygltf::GetNumComponentsInType(a.type));
    const std::size_t stride = v.byteStride > 0 ? v.byteStride : size;
    return model.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset +
           i * stride;
}

// Component c of element i of an accessor, as the glTF spec decodes it.
double componentOf(const tinygltf::Model& model, int accessor, std::size_t i, int c) {
    const tinygltf::Accessor& a = model.accessors[std::size_t(accessor)];
    const std::uint8_t* e = elementOf(model, accessor, i);
    switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, e + 4 * c, 4);
            return f;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            std::int16_t v;
            std::memcpy(&v, e + 2 * c, 2);
            return a.normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t v;
            std::memcpy(&v, e + 2 * c, 2);
            return a.normalized ? v / 65535.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            std::uint32_t v;
            std::memcpy(&v, e + 4 * c, 4);
            return v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return a.normalized ? e[c] / 255.0 : e[c];
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const auto v = std::int8_t(e[c]);
            return a.normalized ? std::max(v / 127.0, -1.0) : v;
        }
        default:
            ADD_FAILURE() << "unexpected component type " << a.componentType;
            return 0.0;
    }
}

SkinnedFibers skinFibers(const tinygltf::Model& model, int key = -1) {
    std::vector<tinygltf::Node> nodes = model.nodes;
    if (key >= 0) {
        const tinygltf::Animation& animation = model.animations.at(0);
        for (const tinygltf::AnimationChannel& c : animation.channels) {
            const int output = animation.samplers[std::size_t(c.sampler)].output;
            tinygltf::Node& n = nodes[std::size_t(c.target_node)];
            std::vector<double>& values = c.target_path == "rotation" ? n.rotation : n.translation;
            for (std::size_t k = 0; k < values.size(); ++k)
                values[k] = componentOf(model, output, std::size_t(key), int(k));
        }
    }
    std::vector<int> parent(nodes.size(), -1);
    for (std::size_t n = 0; n < nodes.size(); ++n) {
        for (const int c : nodes[n].children) parent[std::size_t(c)] = int(n);
    }
    const auto world = [&](int n) {
        glm::dmat4 m(1.0);
        for (; n >= 0 && nodes[std::size_t(n)].name != "z_up"; n = parent[std::size_t(n)])
            m = nodeMatrix(nodes[std::size_t(n)]) * m;
        return m;
    };
    SkinnedFibers out;
    for (const tinygltf::Node& node : nodes) {
        if (node.skin < 0) continue;
        const tinygltf::Skin& skinObject = model.skins[std::size_t(node.skin)];
        std::vector<glm::dmat4> joints;
        std::vector<FiberId> fiberOf;
        for (std::size_t j = 0; j < skinObject.joints.size(); ++j) {
            float m[16];
            std::memcpy(m, elementOf(model, skinObject.inverseBindMatrices, j), 64);
            joints.push_back(world(skinObject.joints[j]) * glm::dmat4(glm::make_mat4(m)));
            const std::string& name = nodes[std::size_t(skinObject.joints[j])].name;
            fiberOf.push_back(FiberId(std::stoul(name.substr(std::string("fiber_").size()))));
        }
        for (const tinygltf::Primitive& p : model.meshes[std::size_t(node.mesh)].primitives) {
            const int position = p.attributes.at("POSITION");
            const int jointIndex = p.attributes.at("JOINTS_0");
            const int weight = p.attributes.at("WEIGHTS_0");
            for (std::size_t v = 0; v < model.accessors[std::size_t(position)].count; ++v) {
                const glm::dvec4 rest(componentOf(model, position, v, 0),
                                      componentOf(model, position, v, 1),
                                      componentOf(model, position, v, 2), 1.0);
                glm::dvec3 skinned(0.0);
                for (int c = 0; c < 4; ++c) {
                    const auto j = std::size_t(componentOf(model, jointIndex, v, c));
                    skinned += componentOf(model, weight, v, c) * glm::dvec3(joints[j] * rest);
                }
                const auto first = std::size_t(componentOf(model, jointIndex, v, 0));
                out.vertices[fiberOf[first]].push_back(skinned);
            }
        }
        // Half a step of the largest half-extent (the uniform scale), on each of three axes.
        const glm::dmat4 rest = world(skinObject.joints.front());
        float m[16];
        std::memcpy(m, elementOf(model, skinObject.inverseBindMatrices, 0), 64);
        const glm::dmat4 scale = rest * glm::dmat4(glm::make_mat4(m));
        out.quantizationBound =
            std::max(out.quantizationBound,
                     glm::length(glm::dvec3(scale[0])) * (0.5 / 32767.0) * std::sqrt(3.0));
    }
    return out;
}

// The largest distance between the file's skinned fibers and the library's skin of `world`: the
// skin's vertices in order, then a textured column's seam, ring by ring its first vertex again.
double worstVertexError(const SkinnedFibers& fibers, const skin::Mesh& mesh) {
    double worst = 0.0;
    EXPECT_EQ(fibers.vertices.size(), mesh.fibers.size());
    for (const auto& [f, vertices] : fibers.vertices) {
        const skin::Mesh::Range& range = mesh.fibers[f];
        const std::size_t rings =
            vertices.size() - std::min<std::size_t>(vertices.size(), range.vertexCount);
        EXPECT_EQ(vertices.size(), range.vertexCount + rings) << "fiber " << f;
        const std::size_t perRing = rings == 0 ? 0 : (range.vertexCount - 1) / rings;
        for (std::size_t v = 0; v < vertices.size(); ++v) {
            const std::size_t at =
                v < range.vertexCount ? v : (v - range.vertexCount) * perRing;  // the seam
            worst = std::max(
                worst,
                glm::length(vertices[v] - glm::dvec3(mesh.positions[range.firstVertex + at])));
        }
    }
    return worst;
}

// The quantized export read back by tinygltf and skinned by hand at its rest pose: every fiber
// vertex decodes (16-bit positions, through the bind matrices that carry the dequantization) to
// the library's rest skin, within the stated bound of half a step of 2^-15 of the group's
// half-extent per axis.
TEST(ExportCli, QuantizedFiberPositionsDecodeToTheRestSkin) {
    const auto out = scratch("quantized.glb");
    const std::string sceneFile = (kSource / "tests/data/render/small-reef.toml").string();
    exportAndValidate(sceneFile, out, "--duration 0.2");
    tinygltf::TinyGLTF io;
    tinygltf::Model model;
    std::string error, warning;
    ASSERT_TRUE(io.LoadBinaryFromFile(&model, &error, &warning, out.string())) << error;
    ASSERT_EQ(model.extensionsRequired, std::vector<std::string>{"KHR_mesh_quantization"});
    const SkinnedFibers decoded = skinFibers(model);

    SceneLoadResult loaded = loadSceneFile(sceneFile);
    ASSERT_TRUE(loaded.scene);
    World w(loaded.scene->world);
    skin::SkinBuilder builder(w);
    const double worst = worstVertexError(decoded, builder.build(w));
    // + float32 bind matrices
    EXPECT_LT(worst, decoded.quantizationBound + 1e-6) << "bound " << decoded.quantizationBound;
    EXPECT_GT(decoded.quantizationBound, 0.0);
}

// The largest error of a glTF posed at each of its keys and skinned by hand, against the
// library's skin of `scene` at the same solver step.
double worstErrorAtKeys(const tinygltf::Model& model, const WorldDesc& scene) {
    const int input = model.animations.at(0).samplers.at(0).input;
    const std::size_t keys = model.accessors[std::size_t(input)].count;
    World w(scene);
    skin::SkinBuilder builder(w);
    skin::Mesh mesh = builder.build(w);
    const double dt = w.settings().solver.timeStep;
    double worst = 0.0;
    for (std::size_t key = 0; key < keys; ++key) {
        const double t = componentOf(model, input, key, 0);
        while (w.time() < t - 0.5 * dt) w.step();
        builder.update(w, mesh);
        worst = std::max(worst, worstVertexError(skinFibers(model, int(key)), mesh));
    }
    return worst;
}

tinygltf::Model loadGlb(const std::filesystem::path& file) {
    tinygltf::TinyGLTF io;
    tinygltf::Model model;
    std::string error, warning;
    EXPECT_TRUE(io.LoadBinaryFromFile(&model, &error, &warning, file.string())) << error;
    return model;
}

// The export posed at its keys, skinned by hand, against the library's skin at the same solver
// step: a joint per segment follows it within the quantization's bounds, and the level of detail
// (a joint every three nodes) within a stated fraction of the longest segment.
TEST(ExportCli, PosedKeysFollowTheSimulatedSkin) {
    const std::string sceneFile = (kSource / "tests/data/render/small-reef.toml").string();
    SceneLoadResult loaded = loadSceneFile(sceneFile);
    ASSERT_TRUE(loaded.scene);
    double longestSegment = 0.0;
    for (const FiberDesc& f : loaded.scene->world.fibers) {
        for (std::size_t i = 1; i < f.restNodes.size(); ++i)
            longestSegment =
                std::max(longestSegment, glm::length(f.restNodes[i] - f.restNodes[i - 1]));
    }
    std::map<int, double> worst;  // per segments-per-joint
    for (const int perJoint : {1, 3}) {
        const auto out = scratch(perJoint == 1 ? "posed-1.glb" : "posed-3.glb");
        exportAndValidate(sceneFile, out,
                          fmt::format("--duration 1 --segments-per-joint {}", perJoint));
        worst[perJoint] = worstErrorAtKeys(loadGlb(out), loaded.scene->world);
    }
    // 16-bit rotations, chained: well under a millimetre on this scene.
    EXPECT_LT(worst[1], 2e-4) << "a joint per segment";
    EXPECT_GT(worst[3], worst[1]);
    EXPECT_LT(worst[3], 0.25 * longestSegment) << "a joint every three nodes";
    std::printf(
        "worst vertex error at keys: %.3g m (a joint per segment), %.3g m (every three "
        "nodes); longest segment %.3g m\n",
        worst[1], worst[3], longestSegment);
}

// Triangles as a sorted list, each turned to start at its smallest index (winding kept): the
// meshopt index codec may reorder triangles and turn them.
std::vector<std::array<double, 3>> triangleSet(const tinygltf::Model& model, int accessor) {
    std::vector<std::array<double, 3>> triangles;
    for (std::size_t t = 0; 3 * t < model.accessors[std::size_t(accessor)].count; ++t) {
        std::array<double, 3> tri{};
        for (int c = 0; c < 3; ++c)
            tri[std::size_t(c)] = componentOf(model, accessor, 3 * t + std::size_t(c), 0);
        std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        triangles.push_back(tri);
    }
    std::sort(triangles.begin(), triangles.end());
    return triangles;
}

// --compress meshopt: meshoptimizer's own decoders give back the plain export's file, with the
// same vertices and triangles and rotations within the quaternion filter's step, and the file
// they give back passes the validator and follows the simulated skin as closely as the plain one.
// (three.js plays the compressed file itself: tests/three.)
TEST(ExportCli, AMeshoptExportDecodesToThePlainOne) {
    const std::string sceneFile = (kSource / "tests/data/render/small-reef.toml").string();
    const auto plainFile = scratch("plain.glb"), packedFile = scratch("meshopt.glb");
    const auto unpackedFile = scratch("meshopt-decoded.glb");
    exportAndValidate(sceneFile, plainFile, "--duration 1");
    exportAndValidate(sceneFile, packedFile, "--duration 1 --compress meshopt");
    std::ifstream in(packedFile, std::ios::binary);
    std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), {}};
    const std::size_t packedBytes = bytes.size();
    const auto binaryChunk = [](const std::vector<unsigned char>& glb) {  // after the JSON one
        std::uint32_t json = 0, bin = 0;
        std::memcpy(&json, glb.data() + 12, 4);
        std::memcpy(&bin, glb.data() + 20 + json, 4);
        return bin;
    };
    const std::uint32_t packedBinary = binaryChunk(bytes);
    std::string error;
    ASSERT_TRUE(detail::decompressMeshopt(bytes, error)) << error;
    std::ofstream(unpackedFile, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    int code = -1;
    const std::string report = shell("node '" + (kSource / "tools/gltf/validate.mjs").string() +
                                         "' '" + unpackedFile.string() + "'",
                                     &code);
    EXPECT_EQ(code, 0) << report;
    EXPECT_NE(report.find("errors=0 warnings=0 infos=0"), std::string::npos) << report;

    const tinygltf::Model plain = loadGlb(plainFile), unpacked = loadGlb(unpackedFile);
    std::size_t imageBytes = 0;  // PNG, which no codec takes
    for (const tinygltf::Image& image : plain.images)
        imageBytes += plain.bufferViews[std::size_t(image.bufferView)].byteLength;
    EXPECT_LT(packedBinary - imageBytes, (binaryChunk(bytes) - imageBytes) / 2)
        << "the codecs halve the binary data at least";
    ASSERT_EQ(unpacked.accessors.size(), plain.accessors.size());
    ASSERT_EQ(unpacked.nodes.size(), plain.nodes.size());
    std::set<int> indices, rotations;
    for (const tinygltf::Mesh& m : plain.meshes)
        for (const tinygltf::Primitive& p : m.primitives) indices.insert(p.indices);
    for (const tinygltf::AnimationChannel& c : plain.animations.at(0).channels) {
        if (c.target_path == "rotation")
            rotations.insert(plain.animations[0].samplers[std::size_t(c.sampler)].output);
    }
    double rotationError = 0.0, otherError = 0.0;
    for (int a = 0; a < int(plain.accessors.size()); ++a) {
        const tinygltf::Accessor& want = plain.accessors[std::size_t(a)];
        ASSERT_EQ(unpacked.accessors[std::size_t(a)].count, want.count);
        if (indices.count(a) != 0) {
            EXPECT_EQ(triangleSet(unpacked, a), triangleSet(plain, a)) << "accessor " << a;
            continue;
        }
        const int components = tinygltf::GetNumComponentsInType(want.type);
        for (std::size_t i = 0; i < want.count; ++i) {
            double same = 0.0, opposite = 0.0;  // a quaternion and its negation are one rotation
            for (int c = 0; c < components; ++c) {
                const double w = componentOf(plain, a, i, c), g = componentOf(unpacked, a, i, c);
                same = std::max(same, std::abs(g - w));
                opposite = std::max(opposite, std::abs(g + w));
            }
            if (rotations.count(a) != 0) {
                rotationError = std::max(rotationError, std::min(same, opposite));
            } else {
                otherError = std::max(otherError, same);
            }
        }
    }
    // 16 bits of filter: about a step of the plain export's 16-bit rotations.
    EXPECT_LT(rotationError, 1e-4);
    EXPECT_GT(rotationError, 0.0) << "the quaternion filter is lossy: is it on?";
    // The keyed translations keep 16 bits of their largest component; all else is exact.
    EXPECT_LT(otherError, 2e-5);
    SceneLoadResult loaded = loadSceneFile(sceneFile);
    ASSERT_TRUE(loaded.scene);
    const double worst = worstErrorAtKeys(unpacked, loaded.scene->world);
    EXPECT_LT(worst, 2e-4);
    std::printf(
        "meshopt: %zu bytes of %ju (binary chunk %u of %u); rotations within %.3g, the "
        "rest within %.3g; worst vertex at keys %.3g m\n",
        packedBytes, std::uintmax_t(std::filesystem::file_size(plainFile)), packedBinary,
        binaryChunk(bytes), rotationError, otherError, worst);
}

// A column's species pattern baked into a texture (the Khronos validator checks the PNG and the
// material; three.js draws it: tests/three). The spots cover a tenth of the strawberry
// anemone's texture, the texture coordinates wrap round each ring without a triangle running
// back across the texture, and the column's colours come with the texture (no COLOR_0).
TEST(ExportCli, AColumnPatternIsBakedIntoATexture) {
    const auto out = scratch("textured.glb");
    const std::string sceneFile = (kSource / "tests/data/render/small-reef.toml").string();
    exportAndValidate(sceneFile, out, "--duration 0.2");
    const tinygltf::Model model = loadGlb(out);
    ASSERT_EQ(model.textures.size(), 1u) << "the strawberry anemone's column";
    const tinygltf::Image& image = model.images.at(0);
    const auto channels = std::size_t(image.component);  // tinygltf decodes to RGBA
    ASSERT_GE(channels, 3u);
    std::size_t green = 0;
    for (std::size_t i = 0; i + 2 < image.image.size(); i += channels)
        green += image.image[i + 1] > image.image[i];
    const double cover = double(green) / double(image.image.size() / channels);
    EXPECT_GT(cover, 0.04);
    EXPECT_LT(cover, 0.25);
    int textured = 0;
    for (const tinygltf::Mesh& m : model.meshes) {
        for (const tinygltf::Primitive& p : m.primitives) {
            const auto& material = model.materials[std::size_t(p.material)];
            if (material.pbrMetallicRoughness.baseColorTexture.index < 0) continue;
            ++textured;
            EXPECT_EQ(p.attributes.count("COLOR_0"), 0u);
            const int uv = p.attributes.at("TEXCOORD_0");
            double widest = 0.0;
            for (std::size_t t = 0; 3 * t < model.accessors[std::size_t(p.indices)].count; ++t) {
                double lo = 1e9, hi = -1e9;
                bool disc =
                    false;  // a triangle of the oral disc's fan, whose texels depend on t only
                for (std::size_t c = 0; c < 3; ++c) {
                    const auto v = std::size_t(componentOf(model, p.indices, 3 * t + c, 0));
                    const double s = componentOf(model, uv, v, 0),
                                 tt = componentOf(model, uv, v, 1);
                    EXPECT_GE(tt, 0.0);
                    EXPECT_LE(tt, 1.0);
                    disc = disc || tt > 0.999;
                    lo = std::min(lo, s);
                    hi = std::max(hi, s);
                }
                if (!disc) widest = std::max(widest, hi - lo);
            }
            EXPECT_LT(widest, 0.1) << "a triangle across the texture's seam";
        }
    }
    EXPECT_EQ(textured, 1);

    // 120 feet of one look are more joints than one skin takes (1,024): two skinned parts, one
    // texture.
    const auto many = scratch("many-feet.toml");
    std::ofstream(many) << "[[anemone]]\nspecies = \"actinia-fragacea\"\n"
                           "grid = { count = [12, 10], spacing = [0.1, 0.1] }\n"
                           "tentacle_count = 1\n";
    const auto manyOut = scratch("many-feet.glb");
    exportAndValidate(many.string(), manyOut, "--duration 0.1");
    const tinygltf::Model parts = loadGlb(manyOut);
    EXPECT_EQ(parts.textures.size(), 1u);
    int sharing = 0;
    for (const tinygltf::Material& m : parts.materials)
        sharing += m.pbrMetallicRoughness.baseColorTexture.index == 0;
    EXPECT_EQ(sharing, 2) << "both parts of the feet's look";
}

// A point cache: the skin of every frame, bit for bit as the library builds it, with the mesh
// beside it (Blender's Mesh Cache modifier reads the pair: blender/tests).
TEST(ExportCli, APointCacheHoldsTheSkinOfEveryFrameWithItsMeshBeside) {
    const auto out = scratch("fish.pc2"), mesh = scratch("fish.obj");
    std::filesystem::remove(out);
    std::filesystem::remove(mesh);
    const std::string sceneFile = (kSource / "scenes/fig16-fish-pass.toml").string();
    const CliRun r =
        run("export '" + sceneFile + "' -o '" + out.string() + "' --duration 1 --fps 20");
    ASSERT_EQ(r.exitCode, 0) << r.output;

    std::ifstream in(out, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GE(bytes.size(), 32u);
    EXPECT_EQ(std::string(bytes.data(), 11), "POINTCACHE2");
    std::int32_t version = 0, vertices = 0, samples = 0;
    std::memcpy(&version, bytes.data() + 12, 4);
    std::memcpy(&vertices, bytes.data() + 16, 4);
    std::memcpy(&samples, bytes.data() + 28, 4);
    EXPECT_EQ(version, 1);
    EXPECT_EQ(samples, 21);  // 0, 0.05, ..., 1 s
    ASSERT_EQ(bytes.size(), 32u + std::size_t(samples) * std::size_t(vertices) * 12u);

    SceneLoadResult loaded = loadSceneFile(sceneFile);
    ASSERT_TRUE(loaded.scene);
    World world(loaded.scene->world);
    skin::SkinBuilder builder(world);
    skin::Mesh skinMesh = builder.build(world);
    ASSERT_EQ(std::size_t(vertices), skinMesh.positions.size());
    for (int frame = 0; frame < samples; ++frame) {
        if (frame > 0) world.step();
        builder.update(world, skinMesh);
        EXPECT_EQ(std::memcmp(bytes.data() + 32 + std::size_t(frame) * std::size_t(vertices) * 12,
                              skinMesh.positions.data(), std::size_t(vertices) * 12),
                  0)
            << "frame " << frame;
    }
    std::ifstream obj(mesh);
    std::size_t vLines = 0, fLines = 0;
    for (std::string line; std::getline(obj, line);) {
        vLines += line.rfind("v ", 0) == 0;
        fLines += line.rfind("f ", 0) == 0;
    }
    EXPECT_EQ(vLines, std::size_t(vertices));
    EXPECT_EQ(fLines, skinMesh.indices.size() / 3);
}

// A skin's joint indices are 16-bit: a longer fiber is refused before anything is written.
TEST(ExportCli, AFiberTooLongForAGltfSkinIsRefused) {
    const auto sceneFile = scratch("long-fiber.toml"), out = scratch("long-fiber.glb");
    std::filesystem::remove(out);
    std::ofstream(sceneFile) << "[[fiber_grid]]\ncount = [1, 1]\nspacing = [1.0, 1.0]\n"
                                "node_count = 70000\nsegment_length = 0.001\nradius = 0.0001\n";
    const CliRun r = run("export '" + sceneFile.string() + "' -o '" + out.string() + "'");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("fiber 0 has 70000 nodes"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(".pc2"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ExportCli, AnUnknownFormatIsRefusedWithTheChoices) {
    const auto out = scratch("fish.abc");
    std::filesystem::remove(out);
    const CliRun r = run("export " + scene("fig12-hole.toml") + " -o '" + out.string() + "'");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(".glb"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(".pc2"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(".usda"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
}

// Options of one format given to another are refused (exit 2), and nothing is written.
TEST(ExportCli, AGlbOptionForAnotherFormatIsRefused) {
    const auto out = scratch("fish-options.usda");
    std::filesystem::remove(out);
    for (const char* option : {"--no-quantize", "--segments-per-joint 3", "--compress meshopt"}) {
        const CliRun r = run("export " + scene("fig12-hole.toml") + " -o '" + out.string() +
                             "' --duration 0.1 " + option);
        EXPECT_EQ(r.exitCode, 2) << r.output;
        EXPECT_NE(r.output.find("is for .glb exports only"), std::string::npos) << r.output;
        EXPECT_FALSE(std::filesystem::exists(out));
    }
    const CliRun zero = run("export " + scene("fig12-hole.toml") + " -o '" +
                            scratch("zero.glb").string() + "' --segments-per-joint 0");
    EXPECT_EQ(zero.exitCode, 2) << zero.output;
    const CliRun unknown = run("export " + scene("fig12-hole.toml") + " -o '" +
                               scratch("zip.glb").string() + "' --compress zip");
    EXPECT_EQ(unknown.exitCode, 2) << unknown.output;
    EXPECT_NE(unknown.output.find("meshopt"), std::string::npos) << unknown.output;
}

// The viewer under Xvfb: 24 frames, the fish dragged 0.3 m to the right in the second quarter.
TEST(ViewCli, ScriptedDragMovesTheFishInTheScreenshot) {
    const std::string sceneFile = (kSource / "tests/data/render/marker-fish.toml").string();
    const auto still = scratch("view-still.png"), dragged = scratch("view-dragged.png");
    const auto view = [&](const std::filesystem::path& shot, const std::string& extra) {
        int code = -1;
        const std::string output =
            shell(fmt::format("xvfb-run -a -s '-screen 0 640x480x24' '{}' view '{}' --size 480x320 "
                              "--hide-ui --screenshot '{}' --frames 24 {}",
                              ANEMONE_CLI, sceneFile, shot.string(), extra),
                  &code);
        EXPECT_EQ(code, 0) << output;
    };
    const auto saved = scratch("view-dragged.toml");
    view(still, "");
    view(dragged, "--drag marker:0.3,0,0 --save '" + saved.string() + "'");
    const Png a = readPng(still), b = readPng(dragged);
    ASSERT_EQ(a.width, 480);
    ASSERT_EQ(b.width, 480);
    int countA = 0, countB = 0;
    const double xA = yellowCentreX(a, countA), xB = yellowCentreX(b, countB);
    ASSERT_GT(countA, 50) << "no fish in the still screenshot";
    ASSERT_GT(countB, 50) << "no fish in the dragged screenshot";
    // 0.3 m at 1.2 m with a 40 degree view is about 0.3 / (2 * 1.2 * tan 20) = 34 % of the
    // height: some 110 pixels.
    EXPECT_GT(xB - xA, 60.0) << xA << " -> " << xB;

    // The saved scene has the fish where it was dragged, and loads with no diagnostics.
    const SceneLoadResult original = loadSceneFile(sceneFile), edited = loadSceneFile(saved);
    ASSERT_TRUE(edited.scene) << (edited.diagnostics.empty() ? "" : edited.diagnostics[0].format());
    EXPECT_TRUE(edited.diagnostics.empty());
    const Vec3 moved = edited.scene->world.field.carriers[0].path.at(0.0) -
                       original.scene->world.field.carriers[0].path.at(0.0);
    EXPECT_NEAR(moved.x, 0.3, 1e-9);
    EXPECT_NEAR(moved.y, 0.0, 1e-9);
    EXPECT_EQ(edited.scene->world.fibers.size(), original.scene->world.fibers.size());
}

}  // namespace
}  // namespace anemone
