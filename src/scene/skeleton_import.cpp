#include "skeleton_import.hpp"

#include <fmt/format.h>
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cstring>
#include <sstream>
#include <string_view>
#include <utility>

namespace anemone::detail {
namespace {

/// Counts nodes as chains grow; false (with `error`) past a limit.
struct NodeBudget {
    const ImportLimits& limits;
    std::size_t total = 0;
    bool add(const ImportedChain& chain, std::size_t chainIndex, std::string& error) {
        ++total;
        if (chain.nodes.size() > limits.maxNodesPerChain) {
            error = fmt::format("chain {} has more than {} nodes, the most a fiber may have",
                                chainIndex, limits.maxNodesPerChain);
            return false;
        }
        if (total > limits.maxNodes) {
            error = fmt::format(
                "the chains have more than {} nodes, the most this scene has room "
                "for (see --max-memory)",
                limits.maxNodes);
            return false;
        }
        return true;
    }
};

}  // namespace

std::optional<std::vector<ImportedChain>> importObjPolylines(const std::string& bytes,
                                                             const ImportLimits& limits,
                                                             std::string& error) {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    std::istringstream in(bytes);
    // No material reader: an `mtllib` line opens no other file.
    if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, false)) {
        error = err.empty() ? "not a readable OBJ file" : err;
        return std::nullopt;
    }
    std::vector<ImportedChain> chains;
    NodeBudget budget{limits};
    std::size_t line = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (int count : shape.lines.num_line_vertices) {
            if (count < 2) {
                error =
                    fmt::format("polyline {} has {} vertex; a fiber needs at least 2", line, count);
                return std::nullopt;
            }
            ImportedChain chain;
            for (int k = 0; k < count; ++k) {
                const int v =
                    shape.lines.indices[offset + static_cast<std::size_t>(k)].vertex_index;
                if (v < 0 || 3 * static_cast<std::size_t>(v) + 2 >= attrib.vertices.size()) {
                    error = fmt::format("polyline {} refers to vertex {} of {}", line, v + 1,
                                        attrib.vertices.size() / 3);
                    return std::nullopt;
                }
                chain.nodes.push_back({attrib.vertices[3 * v], attrib.vertices[3 * v + 1],
                                       attrib.vertices[3 * v + 2]});
                if (!budget.add(chain, chains.size(), error)) return std::nullopt;
            }
            offset += static_cast<std::size_t>(count);
            chains.push_back(std::move(chain));
            ++line;
        }
    }
    if (chains.empty()) {
        error = "no polylines ('l' elements) in the OBJ file";
        return std::nullopt;
    }
    return chains;
}

namespace {

glm::dmat4 localTransform(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3)
        m = glm::translate(
            m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4) {
        m *= glm::mat4_cast(
            glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    }
    if (node.scale.size() == 3)
        m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
}

// tinygltf's file access, routed through readInputFile: a buffer is read only when it is a
// regular file within the size cap inside the glTF's folder, and an image file is never read.
struct BufferAccess {
    InputFileRules rules;
    std::string firstError;
};

bool anyFileExists(const std::string&, void*) {
    return true;  // existence is for readBuffer to decide, with a message that reveals nothing
}
std::string keepPath(const std::string& path, void*) {
    return path;  // no ~ or $VAR expansion
}
bool readBuffer(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                void* user) {
    auto& access = *static_cast<BufferAccess*>(user);
    const std::string extension = std::filesystem::path(path).extension().string();
    for (const char* image : {".png", ".jpg", ".jpeg", ".ktx2", ".webp", ".basis"}) {
        if (extension == image) return false;  // images are not used: not even read
    }
    std::string error;
    const auto bytes = readInputFile(path, access.rules, error);
    if (!bytes) {
        const std::string message = fmt::format("buffer \"{}\": {}", path, error);
        if (access.firstError.empty()) access.firstError = message;
        if (err) *err += message;
        return false;
    }
    out->assign(bytes->begin(), bytes->end());
    return true;
}
bool refuseWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
    return false;
}
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
    return true;  // only joints are used: an embedded image is never decoded
}

/// The JSON of a glTF: the whole text, or a binary glTF's first chunk (empty when the header is
/// not one; tinygltf then says what is wrong).
std::string_view gltfJson(const std::string& bytes, bool binary) {
    if (!binary) return bytes;
    if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) return {};
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, sizeof length);  // little-endian, as the format is
    return std::string_view(bytes).substr(20, length);
}

/// Every node's parent, or an error when the hierarchy is not a forest: a node that is its own
/// child, one listed twice, one with two parents, or a cycle.
std::optional<std::vector<int>> parentsOf(const tinygltf::Model& model, std::string& error) {
    const int count = static_cast<int>(model.nodes.size());
    std::vector<int> parent(model.nodes.size(), -1);
    for (int n = 0; n < count; ++n) {
        for (const int c : model.nodes[static_cast<std::size_t>(n)].children) {
            if (c < 0 || c >= count) {
                error = fmt::format("node {} has child {}, but there are {} nodes", n, c, count);
                return std::nullopt;
            }
            if (c == n) {
                error = fmt::format("node {} is its own child", n);
                return std::nullopt;
            }
            int& p = parent[static_cast<std::size_t>(c)];
            if (p >= 0) {
                error = p == n ? fmt::format("node {} lists child {} twice", n, c)
                               : fmt::format(
                                     "node {} is a child of both {} and {}; a skeleton "
                                     "is a tree",
                                     c, p, n);
                return std::nullopt;
            }
            p = n;
        }
    }
    // With one parent each, a node that no root reaches lies on a cycle.
    std::vector<char> reached(model.nodes.size(), 0);
    std::vector<int> stack;
    for (int n = 0; n < count; ++n) {
        if (parent[static_cast<std::size_t>(n)] < 0) stack.push_back(n);
    }
    while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        reached[static_cast<std::size_t>(n)] = 1;
        for (const int c : model.nodes[static_cast<std::size_t>(n)].children) stack.push_back(c);
    }
    const auto cyclic = std::find(reached.begin(), reached.end(), 0);
    if (cyclic != reached.end()) {
        error = fmt::format("node {} lies on a cycle of children; a skeleton is a tree",
                            cyclic - reached.begin());
        return std::nullopt;
    }
    return parent;
}

/// World transforms, from the roots down, without recursion.
std::vector<glm::dmat4> worldTransforms(const tinygltf::Model& model,
                                        const std::vector<int>& parent) {
    std::vector<glm::dmat4> world(model.nodes.size(), glm::dmat4(1.0));
    std::vector<int> stack;
    for (std::size_t n = 0; n < model.nodes.size(); ++n) {
        if (parent[n] < 0) stack.push_back(static_cast<int>(n));
    }
    while (!stack.empty()) {
        const auto n = static_cast<std::size_t>(stack.back());
        stack.pop_back();
        const glm::dmat4 local = localTransform(model.nodes[n]);
        world[n] = parent[n] < 0 ? local : world[static_cast<std::size_t>(parent[n])] * local;
        for (const int c : model.nodes[n].children) stack.push_back(c);
    }
    return world;
}

}  // namespace

std::optional<std::vector<ImportedChain>> importGltfSkin(const std::string& bytes, bool binary,
                                                         const std::filesystem::path& folder,
                                                         const ImportLimits& limits,
                                                         std::string& error) {
    constexpr std::size_t kMaxJsonNesting = 64;  // a real glTF nests 6 to 8 levels
    if (jsonNestsDeeperThan(gltfJson(bytes, binary), kMaxJsonNesting)) {
        error = fmt::format("its JSON nests more than {} levels; a glTF needs fewer than 10",
                            kMaxJsonNesting);
        return std::nullopt;
    }
    tinygltf::TinyGLTF loader;
    BufferAccess access{limits.buffers, {}};
    loader.SetFsCallbacks({anyFileExists, keepPath, readBuffer, refuseWrite, &access});
    loader.SetImageLoader(skipImage, nullptr);
    tinygltf::Model model;
    std::string warn, err;
    const std::string baseDir = folder.empty() ? "." : folder.string();
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), baseDir)
               : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                            static_cast<unsigned int>(bytes.size()), baseDir);
    if (!ok) {
        error = !access.firstError.empty() ? access.firstError
                : err.empty()              ? "not a readable glTF file"
                                           : err;
        return std::nullopt;
    }
    if (model.skins.empty()) {
        error = "the glTF file has no skin (export the armature with its mesh)";
        return std::nullopt;
    }
    const auto parent = parentsOf(model, error);
    if (!parent) return std::nullopt;
    const std::vector<glm::dmat4> world = worldTransforms(model, *parent);

    std::vector<ImportedChain> chains;
    NodeBudget budget{limits};
    for (std::size_t s = 0; s < model.skins.size(); ++s) {
        const tinygltf::Skin& skin = model.skins[s];
        std::vector<char> isJoint(model.nodes.size(), 0);
        for (const int j : skin.joints) {
            if (j < 0 || static_cast<std::size_t>(j) >= model.nodes.size()) {
                error = fmt::format("skin {} lists joint {}, but there are {} nodes", s, j,
                                    model.nodes.size());
                return std::nullopt;
            }
            if (isJoint[static_cast<std::size_t>(j)]) {
                error = fmt::format("skin {} lists joint {} twice", s, j);
                return std::nullopt;
            }
            isJoint[static_cast<std::size_t>(j)] = 1;
        }
        auto position = [&](int n) { return Vec3(world[static_cast<std::size_t>(n)][3]); };
        auto radius = [&](int n) -> double {
            const tinygltf::Value& extras = model.nodes[static_cast<std::size_t>(n)].extras;
            return extras.Has("radius") && extras.Get("radius").IsNumber()
                       ? extras.Get("radius").GetNumberAsDouble()
                       : 0.0;
        };
        // Depth first from every root joint, with an explicit stack standing in for the
        // recursion: the first joint child continues a chain; each other one starts a branch on
        // it, made when its turn comes, so chains are numbered as a recursive walk numbers them.
        struct Visit {
            int node, chain;  ///< chain < 0: start a branch here
            int from = -1;    ///< a branch's first node: the joint it grows from
            int fromChain = -1, fromIndex = -1;
        };
        std::vector<Visit> stack;
        for (const int j : skin.joints) {
            const int p = (*parent)[static_cast<std::size_t>(j)];
            if (p >= 0 && isJoint[static_cast<std::size_t>(p)]) continue;  // not a root joint
            chains.emplace_back();
            stack.push_back({j, static_cast<int>(chains.size()) - 1});
            while (!stack.empty()) {
                Visit v = stack.back();
                stack.pop_back();
                if (v.chain < 0) {
                    ImportedChain branch;
                    branch.parentChain = v.fromChain;
                    branch.parentNode = v.fromIndex;
                    branch.nodes.push_back(position(v.from));
                    branch.radii.push_back(radius(v.from));
                    chains.push_back(std::move(branch));
                    v.chain = static_cast<int>(chains.size()) - 1;
                }
                ImportedChain& chain = chains[static_cast<std::size_t>(v.chain)];
                chain.nodes.push_back(position(v.node));
                chain.radii.push_back(radius(v.node));
                if (!budget.add(chain, static_cast<std::size_t>(v.chain), error))
                    return std::nullopt;
                const int nodeInChain = static_cast<int>(chain.nodes.size()) - 1;
                std::vector<Visit> next;
                for (const int c : model.nodes[static_cast<std::size_t>(v.node)].children) {
                    if (!isJoint[static_cast<std::size_t>(c)]) continue;
                    next.push_back(next.empty() ? Visit{c, v.chain}
                                                : Visit{c, -1, v.node, v.chain, nodeInChain});
                }
                // Reversed, so the continuation is walked first, as the recursion did.
                stack.insert(stack.end(), next.rbegin(), next.rend());
            }
        }
    }
    // Radii only when every joint of a chain has one.
    for (ImportedChain& chain : chains) {
        if (std::any_of(chain.radii.begin(), chain.radii.end(),
                        [](double r) { return !(r > 0.0); }))
            chain.radii.clear();
    }
    const bool any = std::any_of(chains.begin(), chains.end(),
                                 [](const ImportedChain& c) { return c.nodes.size() >= 2; });
    if (!any) {
        error = "the glTF skin has no chain of two or more joints";
        return std::nullopt;
    }
    return chains;
}

// A state machine over the text (strings and their escapes skipped), no recursion.
bool jsonNestsDeeperThan(std::string_view json, std::size_t maxDepth) {
    std::size_t depth = 0;
    bool inString = false;
    for (std::size_t k = 0; k < json.size(); ++k) {
        const char c = json[k];
        if (inString) {
            if (c == '\\')
                ++k;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > maxDepth) return true;
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return false;
}

}  // namespace anemone::detail
