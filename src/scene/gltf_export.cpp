// glTF 2.0 export: skinned fiber tubes, static ground and rocks, fish on animated nodes.
#include <anemone/export.hpp>
#include <anemone/gltf_export.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <fmt/format.h>
#include <tiny_gltf.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "../io/replace_file.hpp"

namespace anemone {
namespace {

using Skin = FiberLook::Skin;

// Appends typed arrays to the one binary buffer, each in its own 4-byte aligned buffer view, and
// describes them with accessors.
class Writer {
public:
    explicit Writer(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

    template <class T>
    int view(const T* data, std::size_t count, int target) {
        std::vector<unsigned char>& bytes = model_.buffers[0].data;
        while (bytes.size() % 4 != 0) bytes.push_back(0);
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = bytes.size();
        v.byteLength = count * sizeof(T);
        v.target = target;
        const auto* raw = reinterpret_cast<const unsigned char*>(data);
        bytes.insert(bytes.end(), raw, raw + v.byteLength);
        model_.bufferViews.push_back(v);
        return int(model_.bufferViews.size() - 1);
    }

    // An accessor of `count` elements of `type` (TINYGLTF_TYPE_*) made of `components` floats or
    // integers; min/max over the elements when asked (positions, animation inputs).
    template <class T>
    int accessor(const std::vector<T>& values, int type, int components, int componentType,
                 int target, bool bounds) {
        const std::size_t count = values.size() / std::size_t(components);
        tinygltf::Accessor a;
        a.bufferView = view(values.data(), values.size(), target);
        a.componentType = componentType;
        a.count = count;
        a.type = type;
        if (bounds) {
            a.minValues.assign(std::size_t(components), std::numeric_limits<double>::infinity());
            a.maxValues.assign(std::size_t(components), -std::numeric_limits<double>::infinity());
            for (std::size_t i = 0; i < values.size(); ++i) {
                const std::size_t c = i % std::size_t(components);
                a.minValues[c] = std::min(a.minValues[c], double(values[i]));
                a.maxValues[c] = std::max(a.maxValues[c], double(values[i]));
            }
        }
        model_.accessors.push_back(a);
        return int(model_.accessors.size() - 1);
    }

    int floats(const std::vector<float>& v, int type, int components, bool bounds = false,
               int target = 0) {
        return accessor(v, type, components, TINYGLTF_COMPONENT_TYPE_FLOAT, target, bounds);
    }

private:
    tinygltf::Model& model_;
};

std::vector<float> flatten(const std::vector<glm::vec3>& v) {
    std::vector<float> out;
    out.reserve(v.size() * 3);
    for (const glm::vec3& p : v) out.insert(out.end(), {p.x, p.y, p.z});
    return out;
}

// The joint's rotation: local x, y, z to the frame's normal, binormal, tangent.
glm::dquat frameRotation(const skin::SkinFrame& f) {
    return glm::normalize(glm::quat_cast(glm::dmat3(f.normal, f.binormal, f.tangent)));
}

glm::dmat4 frameMatrix(const skin::SkinFrame& f) {
    glm::dmat4 m(glm::dmat3(f.normal, f.binormal, f.tangent));
    m[3] = glm::dvec4(f.position, 1.0);
    return m;
}

// Keys of one animated node: translations and rotations, quaternions kept on one hemisphere so
// that interpolation takes the short way.
struct NodeKeys {
    std::vector<float> translation, rotation;
    void add(Vec3 t, glm::dquat q) {
        if (rotation.size() >= 4) {
            const std::size_t k = rotation.size() - 4;
            const double dot = rotation[k] * q.x + rotation[k + 1] * q.y + rotation[k + 2] * q.z +
                               rotation[k + 3] * q.w;
            if (dot < 0.0) q = -q;
        }
        translation.insert(translation.end(), {float(t.x), float(t.y), float(t.z)});
        rotation.insert(rotation.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
    }
};

int addMaterial(tinygltf::Model& model, const std::string& name, glm::vec3 colour,
                double roughness) {
    tinygltf::Material m;
    m.name = name;
    m.pbrMetallicRoughness.baseColorFactor = {colour.x, colour.y, colour.z, 1.0};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = roughness;
    m.doubleSided = true;  // ribbons and fins are single sheets
    model.materials.push_back(m);
    return int(model.materials.size() - 1);
}

// A static or node-animated coloured mesh (terrain, rock, fish), COLOR_0 relative to `material`.
int addColouredMesh(tinygltf::Model& model, Writer& writer, const scenery::ColouredMesh& mesh,
                    const std::string& name, int material, glm::vec3 factor,
                    GltfExportStats& stats) {
    tinygltf::Primitive p;
    p.attributes["POSITION"] = writer.floats(flatten(mesh.positions), TINYGLTF_TYPE_VEC3, 3, true,
                                             TINYGLTF_TARGET_ARRAY_BUFFER);
    p.attributes["NORMAL"] = writer.floats(flatten(mesh.normals), TINYGLTF_TYPE_VEC3, 3, false,
                                           TINYGLTF_TARGET_ARRAY_BUFFER);
    std::vector<glm::vec3> relative = mesh.colours;
    for (glm::vec3& c : relative)
        c = glm::clamp(c / glm::max(factor, glm::vec3(1e-6f)), 0.0f, 1.0f);
    p.attributes["COLOR_0"] = writer.floats(flatten(relative), TINYGLTF_TYPE_VEC3, 3, false,
                                            TINYGLTF_TARGET_ARRAY_BUFFER);
    p.indices =
        writer.accessor(mesh.indices, TINYGLTF_TYPE_SCALAR, 1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, false);
    p.material = material;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh m;
    m.name = name;
    m.primitives.push_back(p);
    model.meshes.push_back(m);
    stats.vertices += mesh.positions.size();
    stats.triangles += mesh.indices.size() / 3;
    ++stats.meshes;
    return int(model.meshes.size() - 1);
}

glm::vec3 brightest(std::initializer_list<Colour> colours) {
    glm::vec3 m(0.0f);
    for (const Colour& c : colours) m = glm::max(m, glm::vec3(c[0], c[1], c[2]));
    return glm::max(m, glm::vec3(1e-3f));
}

// The glTF format as an AnimationExporter: begin builds the static meshes, the skinned fibers and
// the fish nodes; every key appends each joint's and each fish's transform; finish writes the
// animation and the .glb.
class GltfExporter final : public AnimationExporter {
public:
    GltfExporter(const GltfExportSettings& exportSettings, GltfExportStats& exportStats)
        : settings(exportSettings), stats(exportStats), writer(model) {
        stats = {};
        model.asset.version = "2.0";
        model.asset.generator = "anemone 0.1.0";
        scene.name = "seascape";
    }

    void begin(const World& world, const KeySchedule& keys) override {
        schedule = keys;
        // The ground: static meshes in world coordinates.
        const Obstacles& obstacles = world.obstacles();
        if (obstacles.terrain) {
            const scenery::ColouredMesh ground = scenery::terrainMesh(*obstacles.terrain);
            const glm::vec3 sand(0.52f, 0.46f, 0.36f);
            tinygltf::Node node;
            node.name = "terrain";
            node.mesh = addColouredMesh(model, writer, ground, "terrain",
                                        addMaterial(model, "sand", sand, 0.95), sand, stats);
            addNode(node, true);
        }
        if (!obstacles.rocks.empty()) {
            const glm::vec3 stone(0.5f, 0.48f, 0.42f);
            const int material = addMaterial(model, "rock", stone, 0.9);
            for (std::size_t r = 0; r < obstacles.rocks.size(); ++r) {
                tinygltf::Node node;
                node.name = fmt::format("rock_{}", r);
                node.mesh = addColouredMesh(model, writer, scenery::rockMesh(obstacles.rocks[r]),
                                            node.name, material, stone, stats);
                addNode(node, true);
            }
        }

        // Fibers: the rest skin bound to one joint per node.
        skin::SkinBuilder skinBuilder(world, {settings.ringVertices, 0});
        const skin::Mesh rest = skinBuilder.build(world);
        const std::vector<glm::vec3> colours = skin::vertexColours(world, rest);
        std::map<std::array<float, 12>, int> materials;  // one per distinct look
        firstJoint.assign(world.fiberCount(), 0);
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            const FiberLook& look = world.fiberDesc(f).look;
            const int n = world.nodeCount(f);
            const skin::Mesh::Range& range = rest.fibers[f];
            const glm::vec3 factor =
                brightest({look.baseColour, look.tipColour, look.stripeColour, look.discColour});
            const std::array<float, 12> key{
                look.baseColour[0],   look.baseColour[1],    look.baseColour[2],
                look.tipColour[0],    look.tipColour[1],     look.tipColour[2],
                look.stripeColour[0], look.stripeColour[1],  look.stripeColour[2],
                float(look.stripes),  float(int(look.skin)), look.discColour[0]};
            auto [it, fresh] = materials.try_emplace(key, 0);
            if (fresh) {
                const std::string name = look.group.empty()
                                             ? fmt::format("fiber_look_{}", materials.size() - 1)
                                             : look.group;
                it->second =
                    addMaterial(model, name, factor, look.skin == Skin::Ribbon ? 0.7 : 0.45);
            }

            std::vector<glm::vec3> positions(
                rest.positions.begin() + range.firstVertex,
                rest.positions.begin() + range.firstVertex + range.vertexCount);
            std::vector<glm::vec3> normals(
                rest.normals.begin() + range.firstVertex,
                rest.normals.begin() + range.firstVertex + range.vertexCount);
            std::vector<glm::vec3> relative(
                colours.begin() + range.firstVertex,
                colours.begin() + range.firstVertex + range.vertexCount);
            for (glm::vec3& c : relative) c = glm::clamp(c / factor, 0.0f, 1.0f);
            std::vector<std::uint16_t> joints(std::size_t(range.vertexCount) * 4, 0);
            std::vector<float> weights(std::size_t(range.vertexCount) * 4, 0.0f);
            for (std::uint32_t v = 0; v < range.vertexCount; ++v) {
                joints[4 * v] =
                    std::uint16_t(skin::vertexNode(look.skin, n, settings.ringVertices, int(v)));
                weights[4 * v] = 1.0f;
            }
            tinygltf::Primitive p;
            p.attributes["POSITION"] = writer.floats(flatten(positions), TINYGLTF_TYPE_VEC3, 3,
                                                     true, TINYGLTF_TARGET_ARRAY_BUFFER);
            p.attributes["NORMAL"] = writer.floats(flatten(normals), TINYGLTF_TYPE_VEC3, 3, false,
                                                   TINYGLTF_TARGET_ARRAY_BUFFER);
            p.attributes["COLOR_0"] = writer.floats(flatten(relative), TINYGLTF_TYPE_VEC3, 3, false,
                                                    TINYGLTF_TARGET_ARRAY_BUFFER);
            p.attributes["JOINTS_0"] = writer.accessor(joints, TINYGLTF_TYPE_VEC4, 4,
                                                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                       TINYGLTF_TARGET_ARRAY_BUFFER, false);
            p.attributes["WEIGHTS_0"] =
                writer.floats(weights, TINYGLTF_TYPE_VEC4, 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
            std::vector<std::uint32_t> indices(
                rest.indices.begin() + range.firstIndex,
                rest.indices.begin() + range.firstIndex + range.indexCount);
            for (std::uint32_t& i : indices) i -= range.firstVertex;
            p.indices = writer.accessor(indices, TINYGLTF_TYPE_SCALAR, 1,
                                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, false);
            p.material = it->second;
            p.mode = TINYGLTF_MODE_TRIANGLES;
            tinygltf::Mesh mesh;
            mesh.name = fmt::format("fiber_{}", f);
            mesh.primitives.push_back(p);
            model.meshes.push_back(mesh);
            ++stats.meshes;
            stats.vertices += range.vertexCount;
            stats.triangles += range.indexCount / 3;

            // Joints under one skeleton node; inverse bind matrices from the rest frames.
            skin::skinFrames(world, f, frames);
            tinygltf::Node skeleton;
            skeleton.name = fmt::format("fiber_{}_skeleton", f);
            const int skeletonIndex = addNode(skeleton, true);
            tinygltf::Skin skinObject;
            skinObject.name = fmt::format("fiber_{}_skin", f);
            skinObject.skeleton = skeletonIndex;
            std::vector<float> inverseBind;
            firstJoint[f] = int(model.nodes.size());
            for (int i = 0; i < n; ++i) {
                const skin::SkinFrame& frame = frames[std::size_t(i)];
                tinygltf::Node joint;
                joint.name = fmt::format("fiber_{}_node_{}", f, i);
                const glm::dquat q = frameRotation(frame);
                joint.translation = {frame.position.x, frame.position.y, frame.position.z};
                joint.rotation = {q.x, q.y, q.z, q.w};
                const int index = addNode(joint, false);
                model.nodes[std::size_t(skeletonIndex)].children.push_back(index);
                skinObject.joints.push_back(index);
                const glm::dmat4 inverse = glm::inverse(frameMatrix(frame));
                for (int c = 0; c < 4; ++c) {
                    for (int r = 0; r < 4; ++r) {
                        // Exactly affine, as the validator checks.
                        inverseBind.push_back(r == 3 ? (c == 3 ? 1.0f : 0.0f)
                                                     : float(inverse[c][r]));
                    }
                }
                ++stats.joints;
            }
            skinObject.inverseBindMatrices = writer.floats(inverseBind, TINYGLTF_TYPE_MAT4, 16);
            model.skins.push_back(skinObject);
            tinygltf::Node
                meshNode;  // skinned meshes sit at the root with no transform of their own
            meshNode.name = mesh.name;
            meshNode.mesh = int(model.meshes.size() - 1);
            meshNode.skin = int(model.skins.size() - 1);
            addNode(meshNode, true);
        }

        // Fish: a mesh per carrier on a node that follows it.
        const FlowField& field = world.field();
        fishNodes.assign(field.carriers.size(), -1);
        for (std::size_t c = 0; c < field.carriers.size(); ++c) {
            const Carrier& carrier = field.carriers[c];
            const double length = scenery::fishLength(carrier.look, world);
            if (length <= 0.0) continue;
            const glm::vec3 factor = brightest({carrier.look.bodyColour, carrier.look.finColour});
            tinygltf::Node node;
            node.name = carrier.name.empty() ? fmt::format("fish_{}", c) : carrier.name;
            node.mesh = addColouredMesh(model, writer, scenery::fishMesh(carrier.look), node.name,
                                        addMaterial(model, node.name, factor, 0.4), factor, stats);
            node.scale = {length, length, length};
            fishNodes[c] = addNode(node, true);
        }

        jointKeys.assign(stats.joints, NodeKeys{});
        fishKeys.assign(field.carriers.size(), NodeKeys{});
    }

    void key(const World& world) override {
        const double t = world.time();
        times.push_back(float(t));
        std::size_t j = 0;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            skin::skinFrames(world, f, frames);
            for (const skin::SkinFrame& frame : frames) {
                jointKeys[j++].add(frame.position, frameRotation(frame));
            }
        }
        const FlowField& field = world.field();
        for (std::size_t c = 0; c < fishNodes.size(); ++c) {
            if (fishNodes[c] < 0) continue;
            const CarrierPose pose = field.carrierPose(c, t);
            fishKeys[c].add(
                pose.position,
                glm::normalize(glm::quat_cast(glm::dmat3(pose.forward, pose.left, pose.up))));
        }
    }

    bool finish(const World& world, const std::filesystem::path& path,
                std::string& error) override {
        tinygltf::Animation animation;
        animation.name = "swim";
        const int input = writer.floats(times, TINYGLTF_TYPE_SCALAR, 1, true);
        auto animate = [&](int node, const NodeKeys& keys) {
            for (const auto& [pathName, values, type, components] :
                 {std::tuple{"translation", &keys.translation, TINYGLTF_TYPE_VEC3, 3},
                  std::tuple{"rotation", &keys.rotation, TINYGLTF_TYPE_VEC4, 4}}) {
                tinygltf::AnimationSampler sampler;
                sampler.input = input;
                sampler.output = writer.floats(*values, type, components);
                sampler.interpolation = "LINEAR";
                animation.samplers.push_back(sampler);
                tinygltf::AnimationChannel channel;
                channel.sampler = int(animation.samplers.size() - 1);
                channel.target_node = node;
                channel.target_path = pathName;
                animation.channels.push_back(channel);
            }
        };
        std::size_t j = 0;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            for (int i = 0; i < world.nodeCount(f); ++i) animate(firstJoint[f] + i, jointKeys[j++]);
        }
        for (std::size_t c = 0; c < fishNodes.size(); ++c) {
            if (fishNodes[c] >= 0) animate(fishNodes[c], fishKeys[c]);
        }
        model.animations.push_back(animation);
        model.scenes.push_back(scene);
        model.defaultScene = 0;
        model.buffers[0].name = "seascape";
        stats.keys = std::uint64_t(schedule.keyCount);
        stats.keyInterval = schedule.keyInterval();
        stats.duration = times.back() - times.front();

        const std::filesystem::path temporary = detail::temporaryBeside(path, ".glb");
        tinygltf::TinyGLTF io;
        if (!io.WriteGltfSceneToFile(&model, temporary.string(), true, true, false, true)) {
            detail::discardTemporary(temporary);
            error = "cannot write the file (does its folder exist? is the disk full?)";
            return false;
        }
        std::error_code ec;
        stats.bytes = std::filesystem::file_size(temporary, ec);
        return detail::replaceWith(temporary, path, error);
    }

private:
    int addNode(tinygltf::Node node, bool root) {
        model.nodes.push_back(std::move(node));
        const int index = int(model.nodes.size() - 1);
        if (root) scene.nodes.push_back(index);
        ++stats.nodes;
        return index;
    }

    const GltfExportSettings& settings;
    GltfExportStats& stats;
    tinygltf::Model model;
    Writer writer;
    tinygltf::Scene scene;
    KeySchedule schedule;
    std::vector<int> firstJoint, fishNodes;  // per fiber, per carrier (-1: not drawn)
    std::vector<skin::SkinFrame> frames;     // scratch
    std::vector<NodeKeys> jointKeys, fishKeys;
    std::vector<float> times;
};

}  // namespace

bool exportGltf(World& world, const GltfExportSettings& settings, const std::filesystem::path& path,
                GltfExportStats& stats, std::string& error) {
    GltfExporter exporter(settings, stats);
    const KeySchedule schedule =
        keySchedule(settings.duration, settings.fps, world.settings().solver.timeStep);
    return exportAnimation(world, exporter, schedule, path, error);
}

}  // namespace anemone
