#include "skeleton_import.hpp"

#include <fmt/format.h>
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <functional>

namespace anemone::detail {

std::optional<std::vector<ImportedChain>> importObjPolylines(const std::filesystem::path& file,
                                                             std::string& error) {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, file.string().c_str(), nullptr,
                          false)) {
        error = err.empty() ? "cannot read the OBJ file" : err;
        return std::nullopt;
    }
    std::vector<ImportedChain> chains;
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (int count : shape.lines.num_line_vertices) {
            ImportedChain chain;
            for (int k = 0; k < count; ++k) {
                const int v =
                    shape.lines.indices[offset + static_cast<std::size_t>(k)].vertex_index;
                if (v < 0 || 3 * static_cast<std::size_t>(v) + 2 >= attrib.vertices.size()) {
                    error = fmt::format("a line refers to vertex {} of {}", v + 1,
                                        attrib.vertices.size() / 3);
                    return std::nullopt;
                }
                chain.nodes.push_back({attrib.vertices[3 * v], attrib.vertices[3 * v + 1],
                                       attrib.vertices[3 * v + 2]});
            }
            offset += static_cast<std::size_t>(count);
            chains.push_back(std::move(chain));
        }
    }
    if (chains.empty()) error = "no polylines ('l' elements) in the OBJ file";
    return chains.empty() ? std::nullopt : std::optional(std::move(chains));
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

}  // namespace

std::optional<std::vector<ImportedChain>> importGltfSkin(const std::filesystem::path& file,
                                                         std::string& error) {
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string warn, err;
    const bool binary = file.extension() == ".glb";
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                           : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
    if (!ok) {
        error = err.empty() ? "cannot read the glTF file" : err;
        return std::nullopt;
    }
    if (model.skins.empty()) {
        error = "the glTF file has no skin (export the armature with its mesh)";
        return std::nullopt;
    }
    // World transforms of every node, from the scene roots.
    std::vector<glm::dmat4> world(model.nodes.size(), glm::dmat4(1.0));
    std::vector<int> parent(model.nodes.size(), -1);
    for (std::size_t n = 0; n < model.nodes.size(); ++n) {
        for (int c : model.nodes[n].children) {
            if (c >= 0 && static_cast<std::size_t>(c) < model.nodes.size())
                parent[static_cast<std::size_t>(c)] = static_cast<int>(n);
        }
    }
    std::function<glm::dmat4(int, int)> transform = [&](int n, int depth) -> glm::dmat4 {
        if (depth > 1000) return glm::dmat4(1.0);  // a cycle: not a tree
        const glm::dmat4 local = localTransform(model.nodes[static_cast<std::size_t>(n)]);
        return parent[static_cast<std::size_t>(n)] < 0
                   ? local
                   : transform(parent[static_cast<std::size_t>(n)], depth + 1) * local;
    };
    for (std::size_t n = 0; n < model.nodes.size(); ++n)
        world[n] = transform(static_cast<int>(n), 0);

    std::vector<ImportedChain> chains;
    for (const tinygltf::Skin& skin : model.skins) {
        std::vector<bool> isJoint(model.nodes.size(), false);
        for (int j : skin.joints) {
            if (j >= 0 && static_cast<std::size_t>(j) < model.nodes.size())
                isJoint[static_cast<std::size_t>(j)] = true;
        }
        auto position = [&](int n) { return Vec3(world[static_cast<std::size_t>(n)][3]); };
        auto radius = [&](int n) -> double {
            const tinygltf::Value& extras = model.nodes[static_cast<std::size_t>(n)].extras;
            return extras.Has("radius") && extras.Get("radius").IsNumber()
                       ? extras.Get("radius").GetNumberAsDouble()
                       : 0.0;
        };
        // Depth first from every root joint: the first child continues a chain, the others start
        // branches on it.
        std::function<void(int, int)> walk = [&](int n, int chainIndex) {
            ImportedChain& chain = chains[static_cast<std::size_t>(chainIndex)];
            chain.nodes.push_back(position(n));
            chain.radii.push_back(radius(n));
            const int nodeInChain = static_cast<int>(chain.nodes.size()) - 1;
            bool continued = false;
            for (int c : model.nodes[static_cast<std::size_t>(n)].children) {
                if (c < 0 || static_cast<std::size_t>(c) >= model.nodes.size() ||
                    !isJoint[static_cast<std::size_t>(c)])
                    continue;
                if (!continued) {
                    continued = true;
                    walk(c, chainIndex);
                } else {
                    ImportedChain branch;
                    branch.parentChain = chainIndex;
                    branch.parentNode = nodeInChain;
                    branch.nodes.push_back(position(n));
                    branch.radii.push_back(radius(n));
                    chains.push_back(std::move(branch));
                    walk(c, static_cast<int>(chains.size()) - 1);
                }
            }
        };
        for (int j : skin.joints) {
            if (j < 0 || static_cast<std::size_t>(j) >= model.nodes.size()) continue;
            const int p = parent[static_cast<std::size_t>(j)];
            if (p >= 0 && isJoint[static_cast<std::size_t>(p)]) continue;  // not a root joint
            chains.emplace_back();
            walk(j, static_cast<int>(chains.size()) - 1);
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

}  // namespace anemone::detail
