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
    // Whether any key's translation leaves `rest` by more than float rounding of its size.
    [[nodiscard]] bool translationMoves(Vec3 rest) const {
        const double tolerance = 1e-6 * std::max(1e-30, glm::length(rest)) + 1e-30;
        for (std::size_t k = 0; k + 2 < translation.size(); k += 3) {
            const Vec3 t(translation[k], translation[k + 1], translation[k + 2]);
            if (glm::length(t - rest) > tolerance) return true;
        }
        return false;
    }
};

glm::dquat poseRotation(const CarrierPose& pose) {
    return glm::normalize(glm::quat_cast(glm::dmat3(pose.forward, pose.left, pose.up)));
}

// glTF is +Y up and the scene +Z up: one root node turned -90 degrees about x carries every
// node of the scene, so (x, y, z) is seen as (x, z, -y).
constexpr std::array<double, 4> kZUpToYUp{-0.70710678118654752, 0.0, 0.0, 0.70710678118654752};

// A fiber's joints are its segments: joint j (0-based) is segment j + 1, with its origin at node
// j and the orientation of node j + 1's skin frame, so that node j + 1's ring (and node 0's, which
// has the same orientation) rides rigidly on it. Joint j hangs from joint j - 1 at (0, 0, L_j) in
// its frame: a constant, so only the rotations are animated and the segments keep their lengths
// however the keys are interpolated. A chain restarts from the skeleton every kChainLength joints
// (keyed in world coordinates there), so that importers that walk the hierarchy recursively are
// never asked for thousands of levels.
constexpr int kChainLength = 64;

bool chainHead(int joint) {
    return joint % kChainLength == 0;
}

// The world transform of joint j, from the fiber's skin frames.
glm::dmat4 jointMatrix(const std::vector<skin::SkinFrame>& frames, int joint) {
    glm::dmat4 m(glm::dmat3(frames[std::size_t(joint) + 1].normal,
                            frames[std::size_t(joint) + 1].binormal,
                            frames[std::size_t(joint) + 1].tangent));
    m[3] = glm::dvec4(frames[std::size_t(joint)].position, 1.0);
    return m;
}

// Joint j's transform relative to its parent (the skeleton, in world coordinates, for a chain's
// head): what its keys hold.
void localJoint(const std::vector<skin::SkinFrame>& frames, int joint, Vec3& translation,
                glm::dquat& rotation) {
    const glm::dmat4 world = jointMatrix(frames, joint);
    const glm::dmat4 local =
        chainHead(joint) ? world : glm::inverse(jointMatrix(frames, joint - 1)) * world;
    translation = Vec3(local[3]);
    rotation = glm::normalize(glm::quat_cast(glm::dmat3(local)));
}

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
        tinygltf::Node up;
        up.name = "z_up";
        up.rotation.assign(kZUpToYUp.begin(), kZUpToYUp.end());
        upNode = addNode(up, true);
        // The ground: static meshes in world coordinates.
        const Obstacles& obstacles = world.obstacles();
        if (obstacles.terrain) {
            const scenery::ColouredMesh ground = scenery::terrainMesh(*obstacles.terrain);
            const glm::vec3 sand(0.52f, 0.46f, 0.36f);
            tinygltf::Node node;
            node.name = "terrain";
            node.mesh = addColouredMesh(model, writer, ground, "terrain",
                                        addMaterial(model, "sand", sand, 0.95), sand, stats);
            addNode(node, false, upNode);
        }
        if (!obstacles.rocks.empty()) {
            const glm::vec3 stone(0.5f, 0.48f, 0.42f);
            const int material = addMaterial(model, "rock", stone, 0.9);
            for (std::size_t r = 0; r < obstacles.rocks.size(); ++r) {
                tinygltf::Node node;
                node.name = fmt::format("rock_{}", r);
                node.mesh = addColouredMesh(model, writer, scenery::rockMesh(obstacles.rocks[r]),
                                            node.name, material, stone, stats);
                addNode(node, false, upNode);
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
                const int node = skin::vertexNode(look.skin, n, settings.ringVertices, int(v));
                joints[4 * v] = std::uint16_t(std::max(node, 1) - 1);  // node i rides on joint i-1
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

            // The joints (one per segment) under one skeleton node; inverse bind matrices from
            // the rest frames.
            skin::skinFrames(world, f, frames);
            tinygltf::Node skeleton;
            skeleton.name = fmt::format("fiber_{}_skeleton", f);
            const int skeletonIndex = addNode(skeleton, false, upNode);
            tinygltf::Skin skinObject;
            skinObject.name = fmt::format("fiber_{}_skin", f);
            skinObject.skeleton = skeletonIndex;
            std::vector<float> inverseBind;
            firstJoint[f] = int(model.nodes.size());
            for (int j = 0; j + 1 < n; ++j) {
                tinygltf::Node joint;
                joint.name = fmt::format("fiber_{}_segment_{}", f, j + 1);
                Vec3 t;
                glm::dquat q;
                localJoint(frames, j, t, q);
                joint.translation = {t.x, t.y, t.z};
                joint.rotation = {q.x, q.y, q.z, q.w};
                const int parent = chainHead(j) ? skeletonIndex : int(model.nodes.size()) - 1;
                const int index = addNode(joint, false, parent);
                skinObject.joints.push_back(index);
                const glm::dmat4 inverse = glm::inverse(jointMatrix(frames, j));
                for (int c = 0; c < 4; ++c) {
                    for (int r = 0; r < 4; ++r) {
                        // Exactly affine, as the validator checks.
                        inverseBind.push_back(r == 3 ? (c == 3 ? 1.0f : 0.0f)
                                                     : float(inverse[c][r]));
                    }
                }
                restJoints.push_back({t, q});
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
            const CarrierPose pose = field.carrierPose(c, world.time());  // its first key
            const glm::dquat q = poseRotation(pose);
            node.translation = {pose.position.x, pose.position.y, pose.position.z};
            node.rotation = {q.x, q.y, q.z, q.w};
            fishNodes[c] = addNode(node, false, upNode);
        }

        jointKeys.assign(static_cast<std::size_t>(stats.joints), NodeKeys{});
        fishKeys.assign(field.carriers.size(), NodeKeys{});
    }

    void key(const World& world) override {
        const double t = world.time();
        times.push_back(float(t));
        std::size_t k = 0;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            skin::skinFrames(world, f, frames);
            for (int j = 0; j + 1 < world.nodeCount(f); ++j) {
                Vec3 translation;
                glm::dquat rotation;
                localJoint(frames, j, translation, rotation);
                jointKeys[k++].add(translation, rotation);
            }
        }
        const FlowField& field = world.field();
        for (std::size_t c = 0; c < fishNodes.size(); ++c) {
            if (fishNodes[c] < 0) continue;
            const CarrierPose pose = field.carrierPose(c, t);
            fishKeys[c].add(pose.position, poseRotation(pose));
        }
    }

    bool finish(const World& world, const std::filesystem::path& path,
                std::string& error) override {
        tinygltf::Animation animation;
        animation.name = "swim";
        const int input = writer.floats(times, TINYGLTF_TYPE_SCALAR, 1, true);
        // Only what moves is keyed: a translation that stays at the rest value (every chained
        // joint in the paper mode, a root fixed in the ground) has no channel.
        auto animate = [&](int node, const NodeKeys& keys, bool translationMoves) {
            for (const auto& [pathName, values, type, components] :
                 {std::tuple{"translation", &keys.translation, TINYGLTF_TYPE_VEC3, 3},
                  std::tuple{"rotation", &keys.rotation, TINYGLTF_TYPE_VEC4, 4}}) {
                if (values == &keys.translation && !translationMoves) continue;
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
        std::size_t k = 0;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            for (int j = 0; j + 1 < world.nodeCount(f); ++j, ++k) {
                const bool moves = jointKeys[k].translationMoves(restJoints[k].translation);
                stats.channels += moves ? 2 : 1;
                animate(firstJoint[f] + j, jointKeys[k], moves);
            }
        }
        for (std::size_t c = 0; c < fishNodes.size(); ++c) {
            if (fishNodes[c] < 0) continue;
            animate(fishNodes[c], fishKeys[c], true);
            stats.channels += 2;
        }
        model.animations.push_back(animation);
        model.scenes.push_back(scene);
        model.defaultScene = 0;
        model.buffers[0].name = "seascape";
        stats.keys = std::uint64_t(schedule.keyCount);
        stats.denseKeys = std::uint64_t(schedule.denseKeys);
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
    // A node at the scene's root, or a child of `parent`.
    int addNode(tinygltf::Node node, bool root, int parent = -1) {
        model.nodes.push_back(std::move(node));
        const int index = int(model.nodes.size() - 1);
        if (root) scene.nodes.push_back(index);
        if (parent >= 0) model.nodes[std::size_t(parent)].children.push_back(index);
        ++stats.nodes;
        return index;
    }

    const GltfExportSettings& settings;
    GltfExportStats& stats;
    tinygltf::Model model;
    Writer writer;
    tinygltf::Scene scene;
    KeySchedule schedule;
    int upNode = -1;
    std::vector<int> firstJoint, fishNodes;  // per fiber, per carrier (-1: not drawn)
    struct RestJoint {
        Vec3 translation;
        glm::dquat rotation;
    };
    std::vector<RestJoint> restJoints;    // per joint, its bind pose
    std::vector<skin::SkinFrame> frames;  // scratch
    std::vector<NodeKeys> jointKeys, fishKeys;
    std::vector<float> times;
};

}  // namespace

namespace {

std::string tooManyNodes(std::size_t fiber, std::size_t nodes) {
    return fmt::format(
        "fiber {} has {} nodes; the glTF export gives a fiber at most {} joints, one per "
        "segment, as its skin's joint indices are 16-bit (use fewer nodes, or export a point "
        "cache: -o FILE.pc2)",
        fiber, nodes, kMaxGltfFiberNodes - 1);
}

}  // namespace

std::string gltfExportProblem(const WorldDesc& world) {
    for (std::size_t f = 0; f < world.fibers.size(); ++f) {
        const std::size_t nodes = world.fibers[f].restNodes.size();
        if (nodes > kMaxGltfFiberNodes) return tooManyNodes(f, nodes);
    }
    return {};
}

bool exportGltf(World& world, const GltfExportSettings& settings, const std::filesystem::path& path,
                GltfExportStats& stats, std::string& error) {
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        if (std::size_t(world.nodeCount(f)) > kMaxGltfFiberNodes) {
            error = tooManyNodes(f, std::size_t(world.nodeCount(f)));
            return false;
        }
    }
    GltfExporter exporter(settings, stats);
    const KeySchedule schedule = keySchedule(settings.duration, settings.fps,
                                             world.settings().solver.timeStep, settings.denseStart);
    return exportAnimation(world, exporter, schedule, path, error, settings.progress);
}

}  // namespace anemone
