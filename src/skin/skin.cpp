// Skinning fibers (paper section 3.2). Frames are carried along the current skeleton by
// parallel transport: the normal of segment i is the normal of segment i-1 turned by the minimal
// rotation between the two tangents, starting from the root's frame, so tubes never twist or flip
// however the fiber bends (docs/paper-map.md#twist-free-frames). Ring i lies in the plane
// orthogonal to segment i (the segment N_{i-1}N_i; ring 0 uses segment 1), radius r_i, as the
// paper's figure 5.
#include <anemone/skin.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "../core/parallel.hpp"

namespace anemone::skin {
namespace {

using Skin = FiberLook::Skin;

// The tip's dome: the closing ring sits on a hemisphere of radius r_top around the top node, at
// this polar angle from the tangent.
constexpr double kDomeAngle = std::numbers::pi / 3.0;

// v turned by the minimal rotation taking unit a to unit b (Rodrigues with k = a x b).
Vec3 minimalRotation(Vec3 a, Vec3 b, Vec3 v) {
    const Vec3 k = glm::cross(a, b);
    const double c = glm::dot(a, b);
    if (c <= -1.0 + 1e-12) return v - 2.0 * glm::dot(v, a) * a;  // opposite: mirror (never twists)
    return v * c + glm::cross(k, v) + k * (glm::dot(k, v) / (1.0 + c));
}

struct FiberInfo {
    Skin skin = Skin::Tube;
    int nodes = 0;
    std::vector<double> radii;
};

}  // namespace

int ringVerticesOf(Skin skin, int ringVertices) {
    constexpr int kColumnRingFactor = 4;
    return skin == Skin::Ribbon   ? 2
           : skin == Skin::Column ? kColumnRingFactor * ringVertices
                                  : ringVertices;
}

SkinCounts skinCounts(Skin skin, int nodes, int ringVertices) {
    const auto n = static_cast<std::uint32_t>(nodes);
    const auto r = static_cast<std::uint32_t>(ringVerticesOf(skin, ringVertices));
    switch (skin) {
        case Skin::Tube:
            return {(n + 1) * r, 2 * r * n + (r - 2)};
        case Skin::Column:
            return {n * r + 1, 2 * r * (n - 1) + r};
        case Skin::Ribbon:
            return {2 * n, 2 * (n - 1)};
    }
    return {};
}

struct SkinBuilder::Impl {
    SkinSettings settings;
    std::vector<FiberInfo> fibers;
    // The ring's directions for each ring size in use (a tube's and a column's), once.
    struct Ring {
        std::vector<double> cos, sin;
    };
    Ring tubeRing, columnRing;
    [[nodiscard]] const Ring& ringOf(Skin skin) const {
        return skin == Skin::Column ? columnRing : tubeRing;
    }
    std::unique_ptr<detail::WorkerThreads> workers;

    // Positions and normals of fiber f into the mesh, from the world's current skeleton.
    void shape(const World& world, FiberId f, Mesh& mesh, std::vector<SkinFrame>& frames) const;
};

SkinBuilder::SkinBuilder(const World& world, const SkinSettings& settings)
    : impl_(std::make_unique<Impl>()) {
    if (settings.ringVertices < 3 || settings.ringVertices > kMaxRingVertices) {
        throw std::invalid_argument("anemone::skin: ringVertices must be 3 to " +
                                    std::to_string(kMaxRingVertices));
    }
    impl_->settings = settings;
    for (const Skin skin : {Skin::Tube, Skin::Column}) {
        const int count = ringVerticesOf(skin, settings.ringVertices);
        Impl::Ring& ring = skin == Skin::Column ? impl_->columnRing : impl_->tubeRing;
        for (int k = 0; k < count; ++k) {
            const double angle = 2.0 * std::numbers::pi * k / count;
            ring.cos.push_back(std::cos(angle));
            ring.sin.push_back(std::sin(angle));
        }
    }
    impl_->workers = std::make_unique<detail::WorkerThreads>(settings.threads);
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        const FiberDesc& d = world.fiberDesc(f);
        impl_->fibers.push_back({d.look.skin, static_cast<int>(d.restNodes.size()), d.radii});
    }
    // The mesh's indices are 32-bit: refuse a skin whose vertex or index count would wrap.
    std::uint64_t vertices = 0, indices = 0;
    for (const FiberInfo& info : impl_->fibers) {
        const std::uint64_t r = std::uint64_t(ringVerticesOf(info.skin, settings.ringVertices));
        const std::uint64_t n = std::uint64_t(info.nodes);
        vertices += (n + 1) * r + 1;
        indices += 3 * (2 * r * n + r);
    }
    if (vertices > 0xffffffffu || indices > 0xffffffffu) {
        throw std::invalid_argument(
            "anemone::skin: " + std::to_string(vertices) + " vertices and " +
            std::to_string(indices) +
            " indices; a skin counts them in 32 bits: fewer ring vertices or fibers");
    }
}

SkinBuilder::~SkinBuilder() = default;
SkinBuilder::SkinBuilder(SkinBuilder&&) noexcept = default;
SkinBuilder& SkinBuilder::operator=(SkinBuilder&&) noexcept = default;
const SkinSettings& SkinBuilder::settings() const {
    return impl_->settings;
}

Mesh SkinBuilder::build(const World& world) {
    const int R = impl_->settings.ringVertices;
    Mesh mesh;
    std::uint32_t vertices = 0, indices = 0;
    for (const FiberInfo& info : impl_->fibers) {
        const SkinCounts c = skinCounts(info.skin, info.nodes, R);
        mesh.fibers.push_back({vertices, c.vertices, indices, 3 * c.triangles});
        vertices += c.vertices;
        indices += 3 * c.triangles;
    }
    mesh.positions.resize(vertices);
    mesh.normals.resize(vertices);
    mesh.uvs.resize(vertices);
    mesh.indices.resize(indices);

    // Topology and UVs, once.
    for (std::size_t f = 0; f < impl_->fibers.size(); ++f) {
        const FiberInfo& info = impl_->fibers[f];
        const Mesh::Range& range = mesh.fibers[f];
        const std::uint32_t v0 = range.firstVertex;
        std::uint32_t* out = mesh.indices.data() + range.firstIndex;
        const auto r = static_cast<std::uint32_t>(ringVerticesOf(info.skin, R));
        auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
            // a-b on one ring, c-d the next, counter-clockwise from outside.
            *out++ = a;
            *out++ = b;
            *out++ = d;
            *out++ = a;
            *out++ = d;
            *out++ = c;
        };
        const int n = info.nodes;
        if (info.skin == Skin::Ribbon) {
            for (int i = 0; i + 1 < n; ++i) {
                const std::uint32_t a = v0 + 2 * static_cast<std::uint32_t>(i);
                quad(a, a + 1, a + 2, a + 3);
            }
            for (int i = 0; i < n; ++i) {
                const float v = static_cast<float>(i) / static_cast<float>(n - 1);
                mesh.uvs[v0 + 2 * static_cast<std::uint32_t>(i)] = {0.0f, v};
                mesh.uvs[v0 + 2 * static_cast<std::uint32_t>(i) + 1] = {1.0f, v};
            }
            continue;
        }
        const int rings = info.skin == Skin::Tube ? n + 1 : n;
        for (int ring = 0; ring + 1 < rings; ++ring) {
            for (std::uint32_t k = 0; k < r; ++k) {
                const std::uint32_t a = v0 + static_cast<std::uint32_t>(ring) * r + k;
                const std::uint32_t b = v0 + static_cast<std::uint32_t>(ring) * r + (k + 1) % r;
                quad(a, b, a + r, b + r);
            }
        }
        const std::uint32_t last = v0 + static_cast<std::uint32_t>(rings - 1) * r;
        if (info.skin == Skin::Tube) {
            for (std::uint32_t k = 1; k + 1 < r; ++k) {  // a fan over the closing ring
                *out++ = last;
                *out++ = last + k;
                *out++ = last + k + 1;
            }
        } else {
            const std::uint32_t centre = v0 + static_cast<std::uint32_t>(rings) * r;
            for (std::uint32_t k = 0; k < r; ++k) {
                *out++ = centre;
                *out++ = last + k;
                *out++ = last + (k + 1) % r;
            }
            mesh.uvs[centre] = {0.5f, 1.0f};
        }
        for (int ring = 0; ring < rings; ++ring) {
            const float v = std::min(1.0f, static_cast<float>(ring) / static_cast<float>(n - 1));
            for (std::uint32_t k = 0; k < r; ++k) {
                mesh.uvs[v0 + static_cast<std::uint32_t>(ring) * r + k] = {
                    static_cast<float>(k) / static_cast<float>(r), v};
            }
        }
    }
    update(world, mesh);
    return mesh;
}

void skinFrames(const World& world, FiberId fiber, std::vector<SkinFrame>& out) {
    const int n = world.nodeCount(fiber);
    out.resize(static_cast<std::size_t>(n));
    thread_local std::vector<Vec3> nodes;
    nodes.resize(static_cast<std::size_t>(n));
    world.copyNodePositions(fiber, nodes);
    // Root frame: its normal, from the world (it turns with an anchored root's parent).
    const NodeFrame root = world.nodeFrame(fiber, 0);
    Vec3 tangent = glm::normalize(nodes[1] - nodes[0]);
    Vec3 normal = minimalRotation(root.tangent, tangent, root.normal);
    normal = glm::normalize(normal - glm::dot(normal, tangent) * tangent);
    for (int i = 0; i < n; ++i) {
        // Tangent of segment i (ring 0 takes segment 1's), the normal carried to it.
        const std::size_t s = static_cast<std::size_t>(std::max(i, 1));
        const Vec3 next = glm::normalize(nodes[s] - nodes[s - 1]);
        normal = glm::normalize(minimalRotation(tangent, next, normal));
        tangent = next;
        out[static_cast<std::size_t>(i)] = {nodes[static_cast<std::size_t>(i)], tangent, normal,
                                            glm::cross(tangent, normal)};
    }
}

int vertexNode(Skin skin, int nodes, int ringVertices, int vertex) {
    const int perNode = ringVerticesOf(skin, ringVertices);
    return std::min(vertex / perNode, nodes - 1);
}

glm::vec3 fiberColour(const FiberLook& look, float along) {
    const glm::vec3 base(look.baseColour[0], look.baseColour[1], look.baseColour[2]);
    const glm::vec3 tip(look.tipColour[0], look.tipColour[1], look.tipColour[2]);
    glm::vec3 c = base + (tip - base) * along;
    // Bands with soft edges: a stripe where the phase is in the upper part of a period.
    if (look.stripes > 0) {
        const glm::vec3 stripe(look.stripeColour[0], look.stripeColour[1], look.stripeColour[2]);
        const float phase = along * static_cast<float>(look.stripes);
        const float t = phase - std::floor(phase);
        const float w = std::clamp((std::abs(t - 0.5f) - 0.2f) * 10.0f, 0.0f, 1.0f);
        c = c + (stripe - c) * (1.0f - w);
    }
    return c;
}

std::vector<glm::vec3> vertexColours(const World& world, const Mesh& mesh) {
    std::vector<glm::vec3> colours(mesh.positions.size());
    for (FiberId f = 0; f < mesh.fibers.size() && f < world.fiberCount(); ++f) {
        const FiberLook& look = world.fiberDesc(f).look;
        const Mesh::Range& range = mesh.fibers[f];
        for (std::uint32_t v = range.firstVertex; v < range.firstVertex + range.vertexCount; ++v) {
            colours[v] = fiberColour(look, mesh.uvs[v].y);
        }
        if (look.skin == Skin::Column) {  // the oral disc's centre
            colours[range.firstVertex + range.vertexCount - 1] =
                glm::vec3(look.discColour[0], look.discColour[1], look.discColour[2]);
        }
    }
    return colours;
}

void SkinBuilder::Impl::shape(const World& world, FiberId f, Mesh& mesh,
                              std::vector<SkinFrame>& frames) const {
    const FiberInfo& info = fibers[f];
    const int n = info.nodes;
    const int R = ringVerticesOf(info.skin, settings.ringVertices);
    const Ring& ring = ringOf(info.skin);
    skinFrames(world, f, frames);
    const std::uint32_t v0 = mesh.fibers[f].firstVertex;
    for (int i = 0; i < n; ++i) {
        const SkinFrame& frame = frames[static_cast<std::size_t>(i)];
        const double radius = info.radii[static_cast<std::size_t>(i)];
        const Vec3 p = frame.position;
        if (info.skin == Skin::Ribbon) {
            const std::uint32_t a = v0 + 2 * static_cast<std::uint32_t>(i);
            mesh.positions[a] = glm::vec3(p - radius * frame.normal);
            mesh.positions[a + 1] = glm::vec3(p + radius * frame.normal);
            mesh.normals[a] = mesh.normals[a + 1] = glm::vec3(frame.binormal);
            continue;
        }
        // A tapering tube's surface leans by the slope of its radius.
        const double slope =
            i + 1 < n ? (info.radii[static_cast<std::size_t>(i + 1)] - radius) /
                            glm::length(frames[static_cast<std::size_t>(i + 1)].position - p)
                      : 0.0;
        for (int k = 0; k < R; ++k) {
            const Vec3 radial = ring.cos[static_cast<std::size_t>(k)] * frame.normal +
                                ring.sin[static_cast<std::size_t>(k)] * frame.binormal;
            const std::uint32_t v = v0 + static_cast<std::uint32_t>(i * R + k);
            mesh.positions[v] = glm::vec3(p + radius * radial);
            mesh.normals[v] = glm::vec3(glm::normalize(radial - slope * frame.tangent));
        }
    }
    const SkinFrame& last = frames.back();
    const double topRadius = info.radii.back();
    if (info.skin == Skin::Tube) {
        // The closing ring on the tip's dome.
        for (int k = 0; k < R; ++k) {
            const Vec3 radial = ring.cos[static_cast<std::size_t>(k)] * last.normal +
                                ring.sin[static_cast<std::size_t>(k)] * last.binormal;
            const Vec3 direction =
                std::cos(kDomeAngle) * last.tangent + std::sin(kDomeAngle) * radial;
            const std::uint32_t v = v0 + static_cast<std::uint32_t>(n * R + k);
            mesh.positions[v] = glm::vec3(last.position + topRadius * direction);
            mesh.normals[v] = glm::vec3(direction);
        }
    } else if (info.skin == Skin::Column) {
        const std::uint32_t centre = v0 + static_cast<std::uint32_t>(n * R);
        mesh.positions[centre] = glm::vec3(last.position);
        mesh.normals[centre] = glm::vec3(last.tangent);
    }
}

void SkinBuilder::update(const World& world, Mesh& mesh) {
    if (mesh.fibers.size() != impl_->fibers.size()) {
        throw std::invalid_argument(
            "anemone::skin::SkinBuilder::update: the mesh is not this world's");
    }
    // A world of other fibers (another count, other node counts) would be read out of bounds.
    bool same = world.fiberCount() == impl_->fibers.size();
    for (FiberId f = 0; same && f < world.fiberCount(); ++f)
        same = world.nodeCount(f) == impl_->fibers[f].nodes;
    if (!same) {
        throw std::invalid_argument(
            "anemone::skin::SkinBuilder::update: a world with other fibers than the skin's");
    }
    impl_->workers->parallelFor(impl_->fibers.size(), [&](std::size_t f) {
        thread_local std::vector<SkinFrame> frames;
        impl_->shape(world, static_cast<FiberId>(f), mesh, frames);
    });
}

}  // namespace anemone::skin
