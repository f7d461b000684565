// Procedural meshes for the seascape around the fibers (see anemone/scenery.hpp).
#include <anemone/scenery.hpp>

#include <glm/geometric.hpp>
#include <glm/gtc/noise.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>

namespace anemone::scenery {
namespace {

// Vertex normals as the area-weighted sum of the faces around each vertex.
void smoothNormals(ColouredMesh& mesh) {
    mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        const glm::vec3 n = glm::cross(mesh.positions[b] - mesh.positions[a],
                                       mesh.positions[c] - mesh.positions[a]);
        mesh.normals[a] += n;
        mesh.normals[b] += n;
        mesh.normals[c] += n;
    }
    for (glm::vec3& n : mesh.normals) {
        const float length = glm::length(n);
        n = length > 0.0f ? n / length : glm::vec3(0, 0, 1);
    }
}

// Unit icosphere: positions on the sphere and triangles.
void icosphere(int subdivisions, std::vector<glm::vec3>& points,
               std::vector<std::uint32_t>& triangles) {
    const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
    points = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
              {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
    for (glm::vec3& p : points) p = glm::normalize(p);
    triangles = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                 6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto [it, fresh] = midpoints.try_emplace(key, std::uint32_t(points.size()));
            if (fresh) points.push_back(glm::normalize(points[a] + points[b]));
            return it->second;
        };
        std::vector<std::uint32_t> finer;
        finer.reserve(triangles.size() * 4);
        for (std::size_t t = 0; t < triangles.size(); t += 3) {
            const std::uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
            const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            finer.insert(finer.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        triangles = std::move(finer);
    }
}

}  // namespace

ColouredMesh terrainMesh(const Terrain& terrain, int stride) {
    ColouredMesh mesh;
    stride = std::max(stride, 1);
    const int nx = (terrain.countX - 1) / stride + 1, ny = (terrain.countY - 1) / stride + 1;
    if (nx < 2 || ny < 2) return mesh;
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            const double x = terrain.origin.x + i * stride * terrain.cellSize;
            const double y = terrain.origin.y + j * stride * terrain.cellSize;
            mesh.positions.emplace_back(x, y, terrain.heightAt(x, y));
            mesh.normals.push_back(glm::vec3(terrain.normalAt(x, y)));
            // Sand with darker patches of silt.
            const float patch = glm::perlin(glm::vec2(float(x), float(y)) * 3.0f);
            const float grain = glm::perlin(glm::vec2(float(x), float(y)) * 25.0f);
            mesh.colours.push_back(glm::vec3(0.52f, 0.46f, 0.36f) * (0.85f + 0.15f * patch) +
                                   glm::vec3(0.03f) * grain);
        }
    }
    for (int j = 0; j + 1 < ny; ++j) {
        for (int i = 0; i + 1 < nx; ++i) {
            const auto a = std::uint32_t(j * nx + i), b = a + 1, c = a + std::uint32_t(nx),
                       d = c + 1;
            mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
        }
    }
    return mesh;
}

ColouredMesh rockMesh(const Rock& rock, int subdivisions) {
    ColouredMesh mesh;
    std::vector<glm::vec3> directions;
    icosphere(subdivisions, directions, mesh.indices);
    for (const glm::vec3& d : directions) {
        const double r = rock.surfaceRadius(Vec3(d));
        mesh.positions.push_back(glm::vec3(rock.center + r * Vec3(d)));
        // Grey-brown stone with lichen-green and pale blotches.
        const float n1 = glm::perlin(d * 3.0f + float(rock.seed));
        const float n2 = glm::perlin(d * 9.0f - float(rock.seed));
        glm::vec3 c = glm::vec3(0.42f, 0.38f, 0.34f) * (0.8f + 0.25f * n1);
        c = glm::mix(c, glm::vec3(0.30f, 0.42f, 0.28f), std::clamp(n2 * 1.5f, 0.0f, 0.6f));
        mesh.colours.push_back(c);
    }
    smoothNormals(mesh);
    return mesh;
}

ColouredMesh sphereMesh(int subdivisions, glm::vec3 colour) {
    ColouredMesh mesh;
    icosphere(subdivisions, mesh.positions, mesh.indices);
    mesh.normals = mesh.positions;
    mesh.colours.assign(mesh.positions.size(), colour);
    return mesh;
}

ColouredMesh fishMesh(const Carrier::Look& look) {
    ColouredMesh mesh;
    const glm::vec3 body(look.bodyColour[0], look.bodyColour[1], look.bodyColour[2]);
    const glm::vec3 fin(look.finColour[0], look.finColour[1], look.finColour[2]);
    // The body: rings of an ellipse along x, a spindle from the tail (x = -0.32) to the nose.
    constexpr int kRings = 16, kSides = 12;
    constexpr float kTail = -0.32f, kNose = 0.5f;
    for (int i = 0; i <= kRings; ++i) {
        const float s = float(i) / kRings;  // 0 tail .. 1 nose
        const float x = kTail + (kNose - kTail) * s;
        const float profile =
            std::pow(std::max(std::sin(std::numbers::pi_v<float> * s), 0.0f), 0.75f);
        const float height = 0.16f * profile * (0.6f + 0.4f * s), width = 0.07f * profile;
        for (int k = 0; k < kSides; ++k) {
            const float a = 2.0f * std::numbers::pi_v<float> * float(k) / kSides;
            const glm::vec3 p(x, width * std::cos(a), height * std::sin(a));
            mesh.positions.push_back(p);
            // Darker back, pale belly, a dark band behind the head.
            const float band = std::abs(s - 0.7f) < 0.05f ? 0.35f : 1.0f;
            const float shade = 0.75f + 0.3f * std::sin(a);
            mesh.colours.push_back(body * shade * band);
            mesh.flex.push_back(std::clamp((0.5f - x), 0.0f, 1.0f));
        }
    }
    for (int i = 0; i < kRings; ++i) {
        for (int k = 0; k < kSides; ++k) {
            const auto a = std::uint32_t(i * kSides + k),
                       b = std::uint32_t(i * kSides + (k + 1) % kSides), c = a + kSides,
                       d = b + kSides;
            mesh.indices.insert(mesh.indices.end(), {a, c, d, a, d, b});
        }
    }
    // Fins as thin double-sided triangles: the tail (vertical fork) and a dorsal fin.
    auto triangle = [&](glm::vec3 p, glm::vec3 q, glm::vec3 r) {
        const auto base = std::uint32_t(mesh.positions.size());
        for (const glm::vec3& v : {p, q, r}) {
            mesh.positions.push_back(v);
            mesh.colours.push_back(fin);
            mesh.flex.push_back(std::clamp(0.5f - v.x, 0.0f, 1.0f));
        }
        mesh.indices.insert(mesh.indices.end(),
                            {base, base + 1, base + 2, base, base + 2, base + 1});
    };
    triangle({-0.30f, 0, 0}, {-0.50f, 0, 0.14f}, {-0.42f, 0, 0});
    triangle({-0.30f, 0, 0}, {-0.42f, 0, 0}, {-0.50f, 0, -0.14f});
    triangle({0.15f, 0, 0.10f}, {-0.15f, 0, 0.16f}, {-0.20f, 0, 0.05f});
    triangle({0.05f, 0, -0.08f}, {-0.12f, 0, -0.12f}, {-0.12f, 0, -0.05f});
    // The pectoral fins behind the gills, one a side, which beat about their root on the body:
    // their flex is 2 + the distance from the root, 0 to 1 (kPectoralFlex; the shader's wave).
    for (const float side : {-1.0f, 1.0f}) {
        const auto base = std::uint32_t(mesh.positions.size());
        const glm::vec3 corners[] = {{0.24f, side * 0.062f, -0.02f},
                                     {0.17f, side * 0.066f, -0.035f},
                                     {0.09f, side * 0.15f, -0.07f}};
        const float reach[] = {0.0f, 0.0f, 1.0f};
        for (int k = 0; k < 3; ++k) {
            mesh.positions.push_back(corners[k]);
            mesh.colours.push_back(fin);
            mesh.flex.push_back(kPectoralFlex + reach[k]);
        }
        mesh.indices.insert(mesh.indices.end(),
                            {base, base + 1, base + 2, base, base + 2, base + 1});
    }
    smoothNormals(mesh);
    // The eyes, one on each side of the head: a black pupil in a pale gold iris, as a fan of two
    // rings facing outwards.
    for (const float side : {-1.0f, 1.0f}) {
        constexpr int kRim = 12;
        constexpr float kEyeRadius = 0.026f;
        const glm::vec3 centre(0.36f, side * 0.047f, 0.025f), outward(0.0f, side, 0.0f);
        const auto base = std::uint32_t(mesh.positions.size());
        const auto add = [&](glm::vec3 p, glm::vec3 colour) {
            mesh.positions.push_back(p);
            mesh.colours.push_back(colour);
            mesh.normals.push_back(outward);
            mesh.flex.push_back(std::clamp(0.5f - centre.x, 0.0f, 1.0f));
        };
        add(centre + 0.004f * outward, glm::vec3(0.0f));
        for (const auto& [radius, colour] : {std::pair{0.55f * kEyeRadius, glm::vec3(0.0f)},
                                             std::pair{kEyeRadius, glm::vec3(0.8f, 0.7f, 0.35f)}}) {
            for (int k = 0; k < kRim; ++k) {
                const float a = 2.0f * std::numbers::pi_v<float> * float(k) / kRim;
                add(centre + 0.002f * outward + radius * glm::vec3(std::cos(a), 0.0f, std::sin(a)),
                    colour);
            }
        }
        // Counter-clockwise seen from outside: (centre, next, this) on the +y side.
        const auto facing = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            if (side > 0.0f) {
                mesh.indices.insert(mesh.indices.end(), {a, c, b});
            } else {
                mesh.indices.insert(mesh.indices.end(), {a, b, c});
            }
        };
        for (std::uint32_t k = 0; k < kRim; ++k) {
            const std::uint32_t next = (k + 1) % kRim;
            const std::uint32_t inner = base + 1, outer = base + 1 + kRim;
            facing(base, inner + k, inner + next);
            facing(inner + k, outer + k, outer + next);
            facing(inner + k, outer + next, inner + next);
        }
    }
    return mesh;
}

double fishLength(const Carrier::Look& look, const World& world) {
    if (look.length >= 0.0) return look.length;
    Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        for (const Vec3& p : world.fiberDesc(f).restNodes) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    }
    return world.fiberCount() > 0 ? glm::length(hi - lo) / 8.0 : 0.15;
}

float fishWave(float x, float w, double time) {
    const double phase = 2.0 * std::numbers::pi * (1.5 * double(x) - 2.0 * time);
    return 0.08f * w * w * float(std::sin(phase));
}

}  // namespace anemone::scenery
