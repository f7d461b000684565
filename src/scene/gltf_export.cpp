// glTF 2.0 export: skinned fiber tubes, static ground and rocks, fish on animated nodes.
#include <anemone/export.hpp>
#include <anemone/gltf_export.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <fmt/format.h>
#include <stb_image_write.h>
#include <tiny_gltf.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "../io/replace_file.hpp"
#include "export_common.hpp"
#include "gltf_meshopt.hpp"

namespace anemone {
namespace {

using Skin = FiberLook::Skin;

// A value in [-1, 1] as a normalized signed 16-bit or 8-bit integer (glTF's rounding: the
// nearest, so that decoding, max(c / 32767, -1), is within half a step).
std::int16_t quantizeSigned16(double v) {
    return std::int16_t(std::lround(std::clamp(v, -1.0, 1.0) * 32767.0));
}
std::int8_t quantizeSigned8(double v) {
    return std::int8_t(std::lround(std::clamp(v, -1.0, 1.0) * 127.0));
}
std::uint8_t quantizeUnsigned8(double v) {
    return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

// A rest-pose number for the JSON: float precision (9 digits) and no rounding noise below 1e-12,
// which halves the text of tens of thousands of joint nodes. The keys themselves are binary.
double compact(double v) {
    return std::abs(v) < 1e-12 ? 0.0 : std::stod(fmt::format("{:.9g}", v));
}

// Appends typed arrays to the one binary buffer, each in its own 4-byte aligned buffer view, and
// describes them with accessors.
class Writer {
public:
    explicit Writer(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

    // A buffer view of `bytes` bytes; `stride` for interleaved or padded vertex attributes.
    int view(const void* data, std::size_t bytes, int target, std::size_t stride = 0) {
        std::vector<unsigned char>& buffer = model_.buffers[0].data;
        while (buffer.size() % 4 != 0) buffer.push_back(0);
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = buffer.size();
        v.byteLength = bytes;
        v.byteStride = stride;
        v.target = target;
        const auto* raw = static_cast<const unsigned char*>(data);
        buffer.insert(buffer.end(), raw, raw + bytes);
        model_.bufferViews.push_back(v);
        return int(model_.bufferViews.size() - 1);
    }

    // An accessor of `count` elements of `type` (TINYGLTF_TYPE_*) made of `components` floats or
    // integers; min/max over the elements when asked (positions, animation inputs), as stored
    // (integers for an integer type, normalized or not).
    template <class T>
    int accessor(const std::vector<T>& values, int type, int components, int componentType,
                 int target, bool bounds, bool normalized = false) {
        return describe(view(values.data(), values.size() * sizeof(T), target), values, type,
                        components, componentType, bounds, normalized);
    }

    int floats(const std::vector<float>& v, int type, int components, bool bounds = false,
               int target = 0) {
        return accessor(v, type, components, TINYGLTF_COMPONENT_TYPE_FLOAT, target, bounds);
    }

    // Vertex attributes of `components` normalized integers T each (KHR_mesh_quantization's
    // positions and normals, the core's colours and weights), every element padded to `stride`
    // bytes: vertex attributes must start on 4-byte boundaries.
    template <class T>
    int normalizedVertices(const std::vector<T>& values, int type, int components,
                           int componentType, std::size_t stride, bool bounds) {
        const std::size_t count = values.size() / std::size_t(components);
        const std::size_t element = sizeof(T) * std::size_t(components);
        std::vector<unsigned char> padded(count * stride, 0);
        for (std::size_t e = 0; e < count; ++e) {
            std::memcpy(padded.data() + e * stride, values.data() + e * std::size_t(components),
                        element);
        }
        const int v = view(padded.data(), padded.size(), TINYGLTF_TARGET_ARRAY_BUFFER,
                           stride == element ? 0 : stride);
        return describe(v, values, type, components, componentType, bounds, true);
    }

    // An accessor of `count` elements at `byteOffset` in an existing view, no bounds.
    int describeAt(int bufferView, std::size_t byteOffset, std::size_t count, int type,
                   int componentType, bool normalized) {
        tinygltf::Accessor a;
        a.bufferView = bufferView;
        a.byteOffset = byteOffset;
        a.componentType = componentType;
        a.count = count;
        a.type = type;
        a.normalized = normalized;
        model_.accessors.push_back(a);
        return int(model_.accessors.size() - 1);
    }

private:
    template <class T>
    int describe(int bufferView, const std::vector<T>& values, int type, int components,
                 int componentType, bool bounds, bool normalized) {
        tinygltf::Accessor a;
        a.bufferView = bufferView;
        a.componentType = componentType;
        a.count = values.size() / std::size_t(components);
        a.type = type;
        a.normalized = normalized;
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

// Where a fiber's joints sit. With one joint per segment (exact), joint j is segment j + 1, as
// above. With fewer (settings.segmentsPerJoint = K > 1: a level of detail), joint k has its origin
// at node kK, its z axis along the chord to the next joint's origin, and a last joint sits at the
// tip; the nodes between two joints' origins blend the two by their rest arc length. A fiber that
// would not get fewer joints that way keeps one per segment.
struct JointLayout {
    std::vector<int> origins;  // the node at each joint's origin, root to tip
    bool exact = true;         // one joint per segment

    [[nodiscard]] std::size_t size() const { return origins.size(); }
};

JointLayout jointLayout(int nodes, int segmentsPerJoint) {
    JointLayout layout;
    const int segments = nodes - 1;
    const int reduced = (segments + segmentsPerJoint - 1) / segmentsPerJoint + 1;  // + the tip
    if (segmentsPerJoint <= 1 || reduced >= segments) {
        for (int j = 0; j < segments; ++j) layout.origins.push_back(j);
        return layout;
    }
    layout.exact = false;
    for (int node = 0; node < segments; node += segmentsPerJoint) layout.origins.push_back(node);
    layout.origins.push_back(segments);
    return layout;
}

// The world transform of joint k, from the fiber's skin frames.
glm::dmat4 jointMatrix(const std::vector<skin::SkinFrame>& frames, const JointLayout& layout,
                       std::size_t k) {
    const auto at = std::size_t(layout.origins[k]);
    if (layout.exact) {
        glm::dmat4 m(
            glm::dmat3(frames[at + 1].normal, frames[at + 1].binormal, frames[at + 1].tangent));
        m[3] = glm::dvec4(frames[at].position, 1.0);
        return m;
    }
    // Along the chord to the next joint (the tip's: its last segment), twisted as the skin frame
    // of the chord's first segment.
    const bool tip = k + 1 == layout.size();
    const Vec3 z = tip ? frames[at].tangent
                       : glm::normalize(frames[std::size_t(layout.origins[k + 1])].position -
                                        frames[at].position);
    const skin::SkinFrame& twist = frames[tip ? at : at + 1];
    Vec3 x = twist.normal - glm::dot(twist.normal, z) * z;
    // (A span bent by a right angle at its first node: its binormal is across the chord then.)
    if (glm::length(x) < 1e-6) x = twist.binormal - glm::dot(twist.binormal, z) * z;
    x = glm::normalize(x);
    glm::dmat4 m(glm::dmat3(x, glm::cross(z, x), z));
    m[3] = glm::dvec4(frames[at].position, 1.0);
    return m;
}

// Joint k's transform relative to its parent (the skeleton, in world coordinates, for a chain's
// head): what its keys hold.
void localJoint(const std::vector<skin::SkinFrame>& frames, const JointLayout& layout,
                std::size_t k, Vec3& translation, glm::dquat& rotation) {
    const glm::dmat4 world = jointMatrix(frames, layout, k);
    const glm::dmat4 local =
        chainHead(int(k)) ? world : glm::inverse(jointMatrix(frames, layout, k - 1)) * world;
    translation = Vec3(local[3]);
    rotation = glm::normalize(glm::quat_cast(glm::dmat3(local)));
}

// The joints a vertex rides on: `first` with weight 1 - `blend` and `first` + 1 with `blend`
// (in 1/255).
struct VertexJoints {
    std::uint16_t first = 0;
    std::uint8_t blend = 0;
};

// Per node of a fiber, from its rest frames. In a level of detail, each span between two joint
// origins is its joint's rigid body, weighted fully at the span's middle (by rest arc length), and
// the weight passes linearly to the next span's joint (the tip's joint, over the last half span),
// so that a node where two spans meet takes half of each: both put it where it is, and its ring
// turns halfway between them. (Weighting a joint fully at its origin instead doubles the error:
// 2.6 mm against 1.5 mm on the test reef.)
std::vector<VertexJoints> nodeJoints(const JointLayout& layout,
                                     const std::vector<skin::SkinFrame>& rest) {
    const auto nodes = rest.size();
    std::vector<VertexJoints> out(nodes);
    if (layout.exact) {
        // node i rides on joint i - 1 (node 0 on joint 0)
        for (std::size_t i = 1; i < nodes; ++i) out[i].first = std::uint16_t(i - 1);
        return out;
    }
    std::vector<double> arc(nodes, 0.0);
    for (std::size_t i = 1; i < nodes; ++i) {
        arc[i] = arc[i - 1] + glm::length(rest[i].position - rest[i - 1].position);
    }
    const auto spans = double(layout.size() - 1);       // the tip's joint starts none
    const auto weigh = [&](double u) -> VertexJoints {  // u: spans from the root
        if (u <= 0.5) return {0, 0};
        const double lower = std::min(std::floor(u - 0.5), spans - 1.0);
        const double width = lower == spans - 1.0 ? 0.5 : 1.0;  // the tip joint sits at u = spans
        const long blend = std::lround(255.0 * (u - 0.5 - lower) / width);
        // All of the weight on the upper joint: name that one, so no joint has a zero weight.
        if (blend >= 255) return {std::uint16_t(lower + 1.0), 0};
        return {std::uint16_t(lower), std::uint8_t(blend)};
    };
    for (std::size_t k = 0; k + 1 < layout.size(); ++k) {
        const auto from = std::size_t(layout.origins[k]), to = std::size_t(layout.origins[k + 1]);
        for (std::size_t i = from; i < to; ++i) {
            out[i] =
                weigh(double(k) + (arc[i] - arc[from]) / std::max(arc[to] - arc[from], 1e-300));
        }
    }
    out.back().first = std::uint16_t(layout.size() - 1);  // the tip's joint
    return out;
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

// A species' column pattern baked into a texture, in the colours the renderer draws. Its s runs
// once round the column (repeating: each animal's s starts at its own variation, so the spots of
// neighbours do not line up); t runs up the side to kPatternSide at the rim, then across the oral
// disc to 1 at its centre, from the column's colour to the disc's.
constexpr float kPatternSide = 0.9f;
constexpr int kTexelsPerCell = 32;  // sharp spots in a close-up

int powerOfTwoAtLeast(int n) {
    int p = 1;
    while (p < n) p *= 2;
    return p;
}

std::uint8_t srgb8(float linear) {  // glTF's base colour textures are sRGB
    const float c = std::clamp(linear, 0.0f, 1.0f);
    const float encoded = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return std::uint8_t(std::lround(255.0f * encoded));
}

void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(context);
    const auto* bytes = static_cast<const unsigned char*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

// The texture's index, or -1 if PNG encoding failed (the column then keeps its plain colour).
int addPatternTexture(tinygltf::Model& model, Writer& writer, const FiberDesc& fiber,
                      const std::string& name) {
    const FiberLook& look = fiber.look;
    const float along = skin::patternCellsAlong(fiber);
    const int around = std::max(look.patternCells, 1);
    const int width = powerOfTwoAtLeast(kTexelsPerCell * around);
    const int height = powerOfTwoAtLeast(int(std::ceil(kTexelsPerCell * along / kPatternSide)));
    const glm::vec3 column(look.baseColour[0], look.baseColour[1], look.baseColour[2]);
    const glm::vec3 spot(look.patternColour[0], look.patternColour[1], look.patternColour[2]);
    const glm::vec3 disc(look.discColour[0], look.discColour[1], look.discColour[2]);
    const float pixel =
        std::max(float(around) / float(width), along / (kPatternSide * float(height)));
    std::vector<unsigned char> rgb(std::size_t(width) * std::size_t(height) * 3);
    for (int y = 0; y < height; ++y) {
        const float t = (float(y) + 0.5f) / float(height);
        for (int x = 0; x < width; ++x) {
            const float u = (float(x) + 0.5f) / float(width);
            const glm::vec3 c =
                t < kPatternSide
                    ? glm::mix(column, spot,
                               skin::patternCover(look, along, {u, t / kPatternSide}, pixel))
                    : glm::mix(column, disc, (t - kPatternSide) / (1.0f - kPatternSide));
            for (int k = 0; k < 3; ++k) {
                rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3 + std::size_t(k)] =
                    srgb8(c[k]);
            }
        }
    }
    std::vector<unsigned char> png;
    if (stbi_write_png_to_func(appendBytes, &png, width, height, 3, rgb.data(), width * 3) == 0)
        return -1;
    tinygltf::Image image;
    image.name = name;
    image.mimeType = "image/png";
    image.bufferView = writer.view(png.data(), png.size(), 0);
    model.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.wrapS = TINYGLTF_TEXTURE_WRAP_REPEAT;
    sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.sampler = int(model.samplers.size() - 1);
    texture.source = int(model.images.size() - 1);
    model.textures.push_back(texture);
    return int(model.textures.size() - 1);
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

// Fibers that share a look, exported as one skinned mesh: a species' tentacles, its feet, a
// meadow's blades. A look with more segments than kMaxSkinJoints is split into several groups.
struct FiberGroup {
    std::string name;
    std::vector<FiberId> fibers;
};

// Joints per skin. Blender's importer (3.4) makes an armature and an action per skin; it spends
// time that grows with the square of an action's curves, and a mode switch per armature that
// grows with the objects in the scene. The reef imports in 29 s with skins of 1,024 joints, 30 s
// with 512, 43 s with 256 or 4,096, and 73 s with one skin per look (docs/rendering.md).
// (JOINTS_0's 16 bits would allow 65,535.)
constexpr std::size_t kMaxSkinJoints = 1024;
// Vertices per primitive, so that its indices are 16-bit.
constexpr std::size_t kMaxPrimitiveVertices = 65535;

// The bits of each rotation component that meshoptimizer's quaternion filter keeps: as many as
// the 16-bit keys have, so that compression adds no error a viewer can see (docs/decisions/0004).
constexpr int kQuaternionBits = 16;

std::array<float, 13> lookKey(const FiberLook& look) {
    return {look.baseColour[0],   look.baseColour[1],  look.baseColour[2],    look.tipColour[0],
            look.tipColour[1],    look.tipColour[2],   look.stripeColour[0],  look.stripeColour[1],
            look.stripeColour[2], float(look.stripes), float(int(look.skin)), look.discColour[0],
            look.discColour[1]};
}

std::vector<FiberGroup> groupByLook(const World& world, const std::vector<JointLayout>& layouts) {
    std::map<std::pair<std::string, std::array<float, 13>>, std::size_t> index;
    std::vector<FiberGroup> looks;
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        const FiberLook& look = world.fiberDesc(f).look;
        auto [it, fresh] = index.try_emplace({look.group, lookKey(look)}, looks.size());
        if (fresh) {
            const std::string name =
                detail::underscored(look.group.empty() ? "fibers" : look.group);
            looks.push_back({fmt::format("{}_{}", name, looks.size()), {}});
        }
        looks[it->second].fibers.push_back(f);
    }
    std::vector<FiberGroup> groups;
    for (const FiberGroup& look : looks) {
        std::size_t joints = kMaxSkinJoints;  // start a new group at the first fiber
        int part = 0;
        for (const FiberId f : look.fibers) {
            const std::size_t fiberJoints = layouts[f].size();
            if (joints + fiberJoints > kMaxSkinJoints) {
                groups.push_back(
                    {part == 0 ? look.name : fmt::format("{}_{}", look.name, part), {}});
                ++part;
                joints = 0;
            }
            groups.back().fibers.push_back(f);
            joints += fiberJoints;
        }
    }
    return groups;
}

// A skinned group's vertex data before it is written: positions in metres, the joint each
// vertex rides on (within the group's skin), triangles (group-local indices).
struct GroupVertices {
    std::vector<glm::dvec3> positions;
    std::vector<glm::vec3> normals, colours;
    std::vector<glm::vec2> uvs;        // TEXCOORD_0 of a textured column, or none
    std::vector<VertexJoints> joints;  // within the group's skin
    std::vector<std::uint32_t> indices;
    std::vector<std::size_t> fiberFirstVertex;  // where each fiber's vertices start
};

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

        // Fibers: one skinned mesh per look, the rest skins of its fibers merged.
        skin::SkinBuilder skinBuilder(world, {settings.ringVertices, 0});
        const skin::Mesh rest = skinBuilder.build(world);
        const std::vector<glm::vec3> colours = skin::vertexColours(world, rest);
        firstJoint.assign(world.fiberCount(), 0);
        firstRestJoint.assign(world.fiberCount(), 0);
        layouts.clear();
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            layouts.push_back(jointLayout(world.nodeCount(f), settings.segmentsPerJoint));
        }
        for (const FiberGroup& group : groupByLook(world, layouts)) {
            addFiberGroup(world, rest, colours, group);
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
            const glm::dquat q = detail::carrierRotation(pose);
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
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            skin::skinFrames(world, f, frames);
            const JointLayout& layout = layouts[f];
            for (std::size_t k = 0; k < layout.size(); ++k) {
                Vec3 translation;
                glm::dquat rotation;
                localJoint(frames, layout, k, translation, rotation);
                const std::size_t joint = firstRestJoint[f] + k;
                // A level of detail keeps a chained joint at its rest distance along its parent's
                // chord (the chord shortens a little as the span bends), so that only rotations
                // are keyed.
                if (!layout.exact && !chainHead(int(k)))
                    translation = restJoints[joint].translation;
                jointKeys[joint].add(translation, rotation);
            }
        }
        const FlowField& field = world.field();
        for (std::size_t c = 0; c < fishNodes.size(); ++c) {
            if (fishNodes[c] < 0) continue;
            const CarrierPose pose = field.carrierPose(c, t);
            fishKeys[c].add(pose.position, detail::carrierRotation(pose));
        }
    }

    bool finish(const World& world, const std::filesystem::path& path,
                std::string& error) override {
        tinygltf::Animation animation;
        animation.name = "swim";
        // Only what moves is keyed: a translation that stays at the rest value (every chained
        // joint in the paper mode, a root fixed in the ground) has no channel.
        std::vector<Track> tracks;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            for (std::size_t j = 0; j < layouts[f].size(); ++j) {
                const std::size_t k = firstRestJoint[f] + j;
                const int node = firstJoint[f] + int(j);
                if (jointKeys[k].translationMoves(restJoints[k].translation)) {
                    tracks.push_back({node, &jointKeys[k].translation, false});
                }
                tracks.push_back({node, &jointKeys[k].rotation, true});
            }
        }
        for (std::size_t c = 0; c < fishNodes.size(); ++c) {
            if (fishNodes[c] < 0) continue;
            tracks.push_back({fishNodes[c], &fishKeys[c].translation, false});
            tracks.push_back({fishNodes[c], &fishKeys[c].rotation, true});
        }
        const int input = writer.floats(times, TINYGLTF_TYPE_SCALAR, 1, true);
        addTracks(animation, tracks, input);
        stats.channels = tracks.size();
        model.animations.push_back(animation);
        if (settings.quantize) {
            model.extensionsUsed.push_back("KHR_mesh_quantization");
            model.extensionsRequired.push_back("KHR_mesh_quantization");
        }
        model.scenes.push_back(scene);
        model.defaultScene = 0;
        model.buffers[0].name = "seascape";
        stats.keys = std::uint64_t(schedule.keyCount);
        stats.denseKeys = std::uint64_t(schedule.denseKeys);
        stats.keyInterval = schedule.keyInterval();
        stats.duration = times.back() - times.front();

        std::vector<unsigned char> glb = binaryGltf();
        if (glb.empty()) {
            error = "the glTF could not be serialised (internal error)";
            return false;
        }
        if (settings.compression == GltfCompression::Meshopt &&
            !detail::compressWithMeshopt(glb, kQuaternionBits, error)) {
            return false;
        }
        stats.bytes = glb.size();
        return writeFile(glb, path, error);
    }

private:
    // The .glb in memory, or nothing if tinygltf could not write it.
    std::vector<unsigned char> binaryGltf() {
        std::ostringstream stream;
        if (!tinygltf::TinyGLTF().WriteGltfSceneToStream(&model, stream, false, true)) return {};
        const std::string bytes = std::move(stream).str();
        return {bytes.begin(), bytes.end()};
    }

    static bool writeFile(const std::vector<unsigned char>& bytes,
                          const std::filesystem::path& path, std::string& error) {
        return detail::writeFileAtomically(path, bytes.data(), bytes.size(), ".glb", error);
    }

    // One skinned mesh for `group`: a skeleton node under the z-up root, a joint chain per fiber
    // under it, and the merged rest skins split into primitives of 16-bit indices.
    void addFiberGroup(const World& world, const skin::Mesh& rest,
                       const std::vector<glm::vec3>& colours, const FiberGroup& group) {
        const FiberLook& look = world.fiberDesc(group.fibers.front()).look;
        // A column with a pattern carries it as a texture, and its colours with it: one texture
        // per look, shared by the parts a large look is split into.
        int texture = -1;
        if (look.skin == Skin::Column && look.pattern != FiberLook::Pattern::None) {
            const auto [known, fresh] = patternTextures.try_emplace(look.group, -1);
            if (fresh) {
                known->second = addPatternTexture(
                    model, writer, world.fiberDesc(group.fibers.front()), group.name + "_pattern");
            }
            texture = known->second;
        }
        const glm::vec3 factor =
            texture >= 0
                ? glm::vec3(1.0f)
                : brightest({look.baseColour, look.tipColour, look.stripeColour, look.discColour});
        const int material =
            addMaterial(model, group.name, factor, look.skin == Skin::Ribbon ? 0.7 : 0.45);
        if (texture >= 0) {
            model.materials.back().pbrMetallicRoughness.baseColorTexture.index = texture;
        }
        tinygltf::Node skeleton;
        skeleton.name = group.name + "_skeleton";
        const int skeletonIndex = addNode(skeleton, false, upNode);
        tinygltf::Skin skinObject;
        skinObject.name = group.name + "_skin";
        skinObject.skeleton = skeletonIndex;
        std::vector<glm::dmat4> inverseBinds;
        GroupVertices vertices;
        for (const FiberId f : group.fibers) {
            const auto jointBase = std::uint16_t(skinObject.joints.size());
            skin::skinFrames(world, f, frames);
            firstJoint[f] = int(model.nodes.size());
            firstRestJoint[f] = restJoints.size();
            const int n = world.nodeCount(f);
            const JointLayout& layout = layouts[f];
            for (std::size_t k = 0; k < layout.size(); ++k) {
                tinygltf::Node joint;
                joint.name = layout.exact ? fmt::format("fiber_{}_segment_{}", f, k + 1)
                                          : fmt::format("fiber_{}_node_{}", f, layout.origins[k]);
                Vec3 t;
                glm::dquat q;
                localJoint(frames, layout, k, t, q);
                joint.translation = {compact(t.x), compact(t.y), compact(t.z)};
                joint.rotation = {compact(q.x), compact(q.y), compact(q.z), compact(q.w)};
                const int parent = chainHead(int(k)) ? skeletonIndex : int(model.nodes.size()) - 1;
                skinObject.joints.push_back(addNode(joint, false, parent));
                inverseBinds.push_back(glm::inverse(jointMatrix(frames, layout, k)));
                restJoints.push_back({t, q});
                ++stats.joints;
            }
            const std::vector<VertexJoints> ofNode = nodeJoints(layout, frames);
            const skin::Mesh::Range& range = rest.fibers[f];
            const auto base = std::uint32_t(vertices.positions.size());
            vertices.fiberFirstVertex.push_back(base);
            for (std::uint32_t v = 0; v < range.vertexCount; ++v) {
                const std::uint32_t at = range.firstVertex + v;
                vertices.positions.push_back(glm::dvec3(rest.positions[at]));
                vertices.normals.push_back(rest.normals[at]);
                vertices.colours.push_back(glm::clamp(colours[at] / factor, 0.0f, 1.0f));
                const int node = skin::vertexNode(look.skin, n, settings.ringVertices, int(v));
                VertexJoints joints = ofNode[std::size_t(node)];
                joints.first = std::uint16_t(joints.first + jointBase);
                vertices.joints.push_back(joints);
            }
            for (std::uint32_t i = range.firstIndex; i < range.firstIndex + range.indexCount; ++i) {
                vertices.indices.push_back(rest.indices[i] - range.firstVertex + base);
            }
            if (texture >= 0) {
                addColumnTexcoords(rest, range, world.fiberDesc(f).look.variation, n, base,
                                   vertices);
            }
        }
        // Quantized positions are (p - centre) / half in [-1, 1]: the skin's bind matrices take
        // them back to metres (a skinned mesh's node transform is ignored, so that is where the
        // dequantization goes), one uniform scale so that normals stay normal.
        glm::dmat4 dequantize(1.0);
        if (settings.quantize) {
            glm::dvec3 low(std::numeric_limits<double>::max()), high(-low);
            for (const glm::dvec3& p : vertices.positions) {
                low = glm::min(low, p);
                high = glm::max(high, p);
            }
            const glm::dvec3 centre = 0.5 * (low + high);
            const glm::dvec3 extent = 0.5 * (high - low);
            const double half = std::max({extent.x, extent.y, extent.z, 1e-9});
            dequantize = glm::translate(glm::dmat4(1.0), centre) *
                         glm::scale(glm::dmat4(1.0), glm::dvec3(half));
            for (glm::dvec3& p : vertices.positions) p = (p - centre) / half;
        }
        std::vector<float> inverseBind;
        for (const glm::dmat4& inverse : inverseBinds) {
            const glm::dmat4 m = inverse * dequantize;
            for (int c = 0; c < 4; ++c) {
                for (int r = 0; r < 4; ++r) {
                    // Exactly affine, as the validator checks.
                    inverseBind.push_back(r == 3 ? (c == 3 ? 1.0f : 0.0f) : float(m[c][r]));
                }
            }
        }
        skinObject.inverseBindMatrices = writer.floats(inverseBind, TINYGLTF_TYPE_MAT4, 16);
        model.skins.push_back(skinObject);

        tinygltf::Mesh mesh;
        mesh.name = group.name;
        addPrimitives(mesh, vertices, material, skinObject.joints.size());
        model.meshes.push_back(mesh);
        ++stats.meshes;
        stats.vertices += vertices.positions.size();
        stats.triangles += vertices.indices.size() / 3;
        tinygltf::Node meshNode;  // skinned meshes sit at the root with no transform of their own
        meshNode.name = group.name;
        meshNode.mesh = int(model.meshes.size() - 1);
        meshNode.skin = int(model.skins.size() - 1);
        addNode(meshNode, true);
    }

    // TEXCOORD_0 of one column's vertices, just added to `vertices` from `base` (its last index
    // triangles too): s = u + the animal's variation, t = kPatternSide v up the side, 1 at the
    // disc's centre. A ring's first vertex is added again at s + 1, for the triangles that close
    // the ring: without it they would run back across the whole texture.
    void addColumnTexcoords(const skin::Mesh& rest, const skin::Mesh::Range& range, float variation,
                            int nodes, std::uint32_t base, GroupVertices& vertices) const {
        const auto ring = std::uint32_t(skin::ringVerticesOf(Skin::Column, settings.ringVertices));
        const auto rings = std::uint32_t(nodes);
        for (std::uint32_t v = 0; v < range.vertexCount; ++v) {
            const glm::vec2 uv = rest.uvs[range.firstVertex + v];
            vertices.uvs.push_back(v < rings * ring
                                       ? glm::vec2(uv.x + variation, kPatternSide * uv.y)
                                       : glm::vec2(0.5f + variation, 1.0f));
        }
        const auto seam = std::uint32_t(vertices.positions.size());  // ring i's copy: seam + i
        for (std::uint32_t i = 0; i < rings; ++i) {
            const std::uint32_t first = base + i * ring;
            vertices.positions.push_back(vertices.positions[first]);
            vertices.normals.push_back(vertices.normals[first]);
            vertices.colours.push_back(vertices.colours[first]);
            vertices.joints.push_back(vertices.joints[first]);
            vertices.uvs.push_back({1.0f + variation, vertices.uvs[first].y});
        }
        const std::size_t triangles = vertices.indices.size();
        for (std::size_t t = triangles - range.indexCount; t < triangles; t += 3) {
            const auto onRing = [&](std::uint32_t v, std::uint32_t k) {
                return v >= base && v - base < rings * ring && (v - base) % ring == k;
            };
            bool closes = false;
            for (std::size_t c = 0; c < 3; ++c)
                closes = closes || onRing(vertices.indices[t + c], ring - 1);
            if (!closes) continue;
            for (std::size_t c = 0; c < 3; ++c) {
                std::uint32_t& v = vertices.indices[t + c];
                if (onRing(v, 0)) v = seam + (v - base) / ring;
            }
        }
    }

    // The group's vertices as primitives of at most kMaxPrimitiveVertices, whole fibers each.
    void addPrimitives(tinygltf::Mesh& mesh, const GroupVertices& vertices, int material,
                       std::size_t skinJoints) {
        const std::size_t total = vertices.positions.size();
        std::size_t fiber = 0, firstIndex = 0;
        while (fiber < vertices.fiberFirstVertex.size()) {
            const std::size_t begin = vertices.fiberFirstVertex[fiber];
            std::size_t next = fiber + 1;
            const auto endOf = [&](std::size_t k) {
                return k < vertices.fiberFirstVertex.size() ? vertices.fiberFirstVertex[k] : total;
            };
            while (next < vertices.fiberFirstVertex.size() &&
                   endOf(next + 1) - begin <= kMaxPrimitiveVertices) {
                ++next;
            }
            const std::size_t end = endOf(next);
            std::size_t lastIndex = firstIndex;
            while (lastIndex < vertices.indices.size() && vertices.indices[lastIndex] < end) {
                ++lastIndex;
            }
            mesh.primitives.push_back(
                primitive(vertices, begin, end, firstIndex, lastIndex, material, skinJoints));
            fiber = next;
            firstIndex = lastIndex;
        }
    }

    tinygltf::Primitive primitive(const GroupVertices& vertices, std::size_t begin, std::size_t end,
                                  std::size_t firstIndex, std::size_t lastIndex, int material,
                                  std::size_t skinJoints) {
        tinygltf::Primitive p;
        const auto count = end - begin;
        if (settings.quantize) {
            std::vector<std::int16_t> positions;
            std::vector<std::int8_t> normals;
            std::vector<std::uint8_t> colours;
            for (std::size_t v = begin; v < end; ++v) {
                for (int a = 0; a < 3; ++a) {
                    positions.push_back(quantizeSigned16(vertices.positions[v][a]));
                    normals.push_back(quantizeSigned8(vertices.normals[v][a]));
                    colours.push_back(quantizeUnsigned8(vertices.colours[v][a]));
                }
            }
            p.attributes["POSITION"] = writer.normalizedVertices(
                positions, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_COMPONENT_TYPE_SHORT, 8, true);
            p.attributes["NORMAL"] = writer.normalizedVertices(
                normals, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_COMPONENT_TYPE_BYTE, 4, false);
            if (vertices.uvs.empty()) {
                p.attributes["COLOR_0"] =
                    writer.normalizedVertices(colours, TINYGLTF_TYPE_VEC3, 3,
                                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 4, false);
            }
        } else {
            std::vector<float> positions, normals, colours;
            for (std::size_t v = begin; v < end; ++v) {
                for (int a = 0; a < 3; ++a) {
                    positions.push_back(float(vertices.positions[v][a]));
                    normals.push_back(vertices.normals[v][a]);
                    colours.push_back(vertices.colours[v][a]);
                }
            }
            p.attributes["POSITION"] =
                writer.floats(positions, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
            p.attributes["NORMAL"] =
                writer.floats(normals, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
            if (vertices.uvs.empty()) {
                p.attributes["COLOR_0"] = writer.floats(colours, TINYGLTF_TYPE_VEC3, 3, false,
                                                        TINYGLTF_TARGET_ARRAY_BUFFER);
            }
        }
        if (!vertices.uvs.empty()) {  // the texture carries the colours
            std::vector<float> uvs;
            for (std::size_t v = begin; v < end; ++v)
                uvs.insert(uvs.end(), {vertices.uvs[v].x, vertices.uvs[v].y});
            p.attributes["TEXCOORD_0"] =
                writer.floats(uvs, TINYGLTF_TYPE_VEC2, 2, false, TINYGLTF_TARGET_ARRAY_BUFFER);
        }
        // A vertex rides one joint, or blends two (a level of detail); the unused slots
        // have joint 0 and weight 0.
        std::vector<std::uint8_t> weights(4 * count, 0);
        const auto jointsOf = [&](auto type) {
            std::vector<decltype(type)> joints(4 * count, 0);
            for (std::size_t v = 0; v < count; ++v) {
                const VertexJoints& j = vertices.joints[begin + v];
                joints[4 * v] = decltype(type)(j.first);
                weights[4 * v] = std::uint8_t(255 - j.blend);
                if (j.blend > 0) {
                    joints[4 * v + 1] = decltype(type)(j.first + 1);
                    weights[4 * v + 1] = j.blend;
                }
            }
            return joints;
        };
        const bool narrow = skinJoints <= 256;
        const std::vector<std::uint8_t> joints8 =
            narrow ? jointsOf(std::uint8_t{}) : std::vector<std::uint8_t>{};
        const std::vector<std::uint16_t> joints16 =
            narrow ? std::vector<std::uint16_t>{} : jointsOf(std::uint16_t{});
        p.attributes["WEIGHTS_0"] = writer.normalizedVertices(
            weights, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 4, false);
        p.attributes["JOINTS_0"] = narrow ? writer.accessor(joints8, TINYGLTF_TYPE_VEC4, 4,
                                                            TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                                            TINYGLTF_TARGET_ARRAY_BUFFER, false)
                                          : writer.accessor(joints16, TINYGLTF_TYPE_VEC4, 4,
                                                            TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                            TINYGLTF_TARGET_ARRAY_BUFFER, false);
        p.indices = indexAccessor(vertices.indices, firstIndex, lastIndex, begin,
                                  count > kMaxPrimitiveVertices);
        p.material = material;
        p.mode = TINYGLTF_MODE_TRIANGLES;
        return p;
    }

    struct Track {
        int node;
        const std::vector<float>* values;  // xyz per key, or xyzw (a rotation)
        bool rotation;
    };

    // Every track's keys in one buffer view per kind (translations as floats; rotations as
    // normalized shorts, or floats), each track an accessor at its offset there: a view per
    // track would cost its own JSON for each of tens of thousands of tracks.
    void addTracks(tinygltf::Animation& animation, const std::vector<Track>& tracks, int input) {
        std::vector<float> translations, rotations;
        std::vector<std::size_t> offsets;  // per track, in elements of its pool
        for (const Track& t : tracks) {
            std::vector<float>& pool = t.rotation ? rotations : translations;
            offsets.push_back(pool.size());
            pool.insert(pool.end(), t.values->begin(), t.values->end());
        }
        const bool shorts = settings.quantize;
        std::vector<std::int16_t> quantized;
        if (shorts) {
            for (const float v : rotations) quantized.push_back(quantizeSigned16(v));
        }
        const int translationView =
            translations.empty()
                ? -1
                : writer.view(translations.data(), translations.size() * sizeof(float), 0);
        const int rotationView =
            rotations.empty() ? -1
            : shorts ? writer.view(quantized.data(), quantized.size() * sizeof(std::int16_t), 0)
                     : writer.view(rotations.data(), rotations.size() * sizeof(float), 0);
        for (std::size_t i = 0; i < tracks.size(); ++i) {
            const Track& t = tracks[i];
            const std::size_t components = t.rotation ? 4 : 3;
            const bool integer = t.rotation && shorts;
            tinygltf::AnimationSampler sampler;
            sampler.input = input;
            sampler.output = writer.describeAt(
                t.rotation ? rotationView : translationView,
                offsets[i] * (integer ? sizeof(std::int16_t) : sizeof(float)),
                t.values->size() / components, t.rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                integer ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT, integer);
            sampler.interpolation = "LINEAR";
            animation.samplers.push_back(sampler);
            tinygltf::AnimationChannel channel;
            channel.sampler = int(animation.samplers.size() - 1);
            channel.target_node = t.node;
            channel.target_path = t.rotation ? "rotation" : "translation";
            animation.channels.push_back(channel);
        }
    }

    // Triangles [first, last) of a primitive whose vertices start at `base`: 16-bit, or 32-bit
    // for a single fiber with more vertices than 16 bits count.
    int indexAccessor(const std::vector<std::uint32_t>& all, std::size_t first, std::size_t last,
                      std::size_t base, bool wide) {
        const auto local = [&](auto type) {
            std::vector<decltype(type)> out;
            out.reserve(last - first);
            for (std::size_t i = first; i < last; ++i) out.push_back(decltype(type)(all[i] - base));
            return out;
        };
        return wide ? writer.accessor(local(std::uint32_t{}), TINYGLTF_TYPE_SCALAR, 1,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                      TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, false)
                    : writer.accessor(local(std::uint16_t{}), TINYGLTF_TYPE_SCALAR, 1,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                      TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, false);
    }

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
    std::vector<JointLayout> layouts;        // per fiber
    struct RestJoint {
        Vec3 translation;
        glm::dquat rotation;
    };
    std::vector<RestJoint> restJoints;        // per joint, its bind pose, group by group
    std::vector<std::size_t> firstRestJoint;  // per fiber, its first joint in restJoints
    std::vector<skin::SkinFrame> frames;      // scratch
    std::vector<NodeKeys> jointKeys, fishKeys;
    std::vector<float> times;
    std::map<std::string, int> patternTextures;  // per look group: its texture, or -1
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
