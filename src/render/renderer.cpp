// The renderer: fiber skins (rebuilt on the CPU by anemone::skin, blended between the last two
// solver steps in the vertex shader), the sea floor, rocks, fish, singularity gizmos and field
// arrows, with one lighting and fog model for everything (shaders.hpp).
#include <anemone/render.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <epoxy/gl.h>
#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "shaders.hpp"

namespace anemone::render {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

unsigned compile(GLenum stage, const char* body, bool withWater, const char* defines = "") {
    const std::string source =
        std::string("#version 450 core\n") + defines +
        (withWater ? std::string(glsl::kWater) + glsl::kPatterns + "\n" : std::string()) + body;
    const GLuint shader = glCreateShader(stage);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        throw std::runtime_error(
            fmt::format("anemone::render: a shader does not compile: {}", log));
    }
    return shader;
}

unsigned link(const char* vertex, const char* fragment, const char* defines = "") {
    const GLuint program = glCreateProgram();
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex, false, defines);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment, true, defines);
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(program, sizeof log, nullptr, log);
        throw std::runtime_error(fmt::format("anemone::render: a program does not link: {}", log));
    }
    return program;
}

template <class T>
unsigned makeBuffer(const std::vector<T>& data, GLbitfield flags = 0) {
    GLuint buffer = 0;
    glCreateBuffers(1, &buffer);
    glNamedBufferStorage(buffer, GLsizeiptr(std::max<std::size_t>(data.size(), 1) * sizeof(T)),
                         data.empty() ? nullptr : data.data(), flags);
    return buffer;
}

// The surface shader's attributes 0-5 on bindings 0-5, each a tightly packed array.
void describeSurfaceAttributes(GLuint vao) {
    for (GLuint a = 0; a < 6; ++a) {
        glEnableVertexArrayAttrib(vao, a);
        glVertexArrayAttribFormat(vao, a, a == 5 ? 1 : 3, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribBinding(vao, a, a);
    }
}

constexpr GLsizei kVec3 = sizeof(glm::vec3), kFloat = sizeof(float);

// What a static mesh's surface is, for the shader's patterns (shaders.hpp: patternCover, sand):
// the values after FiberLook::Pattern's.
constexpr float kPlainSurface = 0.0f, kSandSurface = 4.0f;
// The ambient occlusion's spheres the surface shader's uOccluders holds (its size, given to it
// as ANEMONE_MAX_OCCLUDERS).
constexpr int kMaxOccluders = 32;

// A static mesh on the GPU.
struct GpuMesh {
    GLuint vao = 0, positions = 0, normals = 0, colours = 0, scalars = 0, indices = 0;
    GLsizei indexCount = 0;
    float surface = kPlainSurface;

    explicit GpuMesh(const scenery::ColouredMesh& mesh) {
        positions = makeBuffer(mesh.positions);
        normals = makeBuffer(mesh.normals);
        colours = makeBuffer(mesh.colours);
        std::vector<float> flex = mesh.flex;
        flex.resize(mesh.positions.size(), 0.0f);
        scalars = makeBuffer(flex);
        indices = makeBuffer(mesh.indices);
        indexCount = GLsizei(mesh.indices.size());
        glCreateVertexArrays(1, &vao);
        describeSurfaceAttributes(vao);
        glVertexArrayVertexBuffer(vao, 0, positions, 0, kVec3);
        glVertexArrayVertexBuffer(vao, 1, positions, 0, kVec3);
        glVertexArrayVertexBuffer(vao, 2, normals, 0, kVec3);
        glVertexArrayVertexBuffer(vao, 3, normals, 0, kVec3);
        glVertexArrayVertexBuffer(vao, 4, colours, 0, kVec3);
        glVertexArrayVertexBuffer(vao, 5, scalars, 0, kFloat);
        glVertexArrayElementBuffer(vao, indices);
    }
    GpuMesh(const GpuMesh&) = delete;
    GpuMesh& operator=(const GpuMesh&) = delete;
    GpuMesh(GpuMesh&& o) noexcept { *this = std::move(o); }
    GpuMesh& operator=(GpuMesh&& o) noexcept {
        std::swap(vao, o.vao);
        std::swap(positions, o.positions);
        std::swap(normals, o.normals);
        std::swap(colours, o.colours);
        std::swap(scalars, o.scalars);
        std::swap(indices, o.indices);
        std::swap(indexCount, o.indexCount);
        std::swap(surface, o.surface);
        return *this;
    }
    ~GpuMesh() {
        glDeleteVertexArrays(1, &vao);
        const GLuint buffers[] = {positions, normals, colours, scalars, indices};
        glDeleteBuffers(5, buffers);
    }
    void draw() const {
        glBindVertexArray(vao);
        glVertexAttrib4f(6, surface, 0.0f, 0.0f, 1.0f);  // attribute 6 is off here: one value
        glDrawElements(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT, nullptr);
    }
};

// The sun's direction (towards it), as the shaders have it (shaders.hpp: waterColour, main).
const glm::vec3 kSunDirection = glm::normalize(glm::vec3(0.25f, 0.35f, 1.0f));
// How far the fibers' diffuse light wraps past the terminator (shaders.hpp, uWrap).
constexpr float kFiberWrap = 0.4f;
// Texels along each side of the shadow map: 6 mm on the reef's 6 m. 2048 doubled the cost of a reef
// frame on llvmpipe (the depth pass filled more pixels than the picture); 1024 keeps it under 2x.
constexpr int kShadowMapSize = 1024;

// Where the surface vertex shader's uniforms are, in one program that uses it.
struct SurfaceUniforms {
    GLint model, kind, blend, tint, alpha, byScalar, wrap;
    explicit SurfaceUniforms(GLuint program)
        : model(glGetUniformLocation(program, "uModel")),
          kind(glGetUniformLocation(program, "uKind")),
          blend(glGetUniformLocation(program, "uBlend")),
          tint(glGetUniformLocation(program, "uTint")),
          alpha(glGetUniformLocation(program, "uAlpha")),
          byScalar(glGetUniformLocation(program, "uColourByScalar")),
          wrap(glGetUniformLocation(program, "uWrap")) {}
    void set(const glm::mat4& m, int kindOf, float blendFactor, glm::vec3 tintBy, float alphaOf,
             int colourByScalar) const {
        glUniformMatrix4fv(model, 1, GL_FALSE, glm::value_ptr(m));
        glUniform1i(kind, kindOf);
        glUniform1f(blend, blendFactor);
        glUniform3fv(tint, 1, glm::value_ptr(tintBy));
        glUniform1f(alpha, alphaOf);
        glUniform1i(byScalar, colourByScalar);
        glUniform1f(wrap, 0.0f);
    }
};

// What a surface program draws. Each has only its own surface detail, because llvmpipe runs
// every side of a branch: one program with all of it would shade every pixel with all of it.
enum SurfaceKind { kSandKind, kFiberKind, kPlainKind, kSurfaceKinds };  // terrain; fibers; the rest

// The programs a pass draws with, one per SurfaceKind, and their uniforms.
struct SurfacePass {
    std::array<GLuint, kSurfaceKinds> programs;
    std::array<SurfaceUniforms, kSurfaceKinds> uniforms;
    explicit SurfacePass(const std::array<GLuint, kSurfaceKinds>& p)
        : programs(p),
          uniforms{SurfaceUniforms(p[0]), SurfaceUniforms(p[1]), SurfaceUniforms(p[2])} {}
    const SurfaceUniforms& use(SurfaceKind kind) const {
        glUseProgram(programs[std::size_t(kind)]);
        return uniforms[std::size_t(kind)];
    }
};

glm::mat4 viewProjection(const Camera& camera, double aspect, double& nearPlane) {
    const double distance = std::max(glm::length(camera.target - camera.position), 1e-3);
    nearPlane = distance * 0.01;
    const glm::dmat4 projection = glm::perspective(
        glm::radians(camera.fovDegrees), std::max(aspect, 1e-3), nearPlane, distance * 50.0);
    return glm::mat4(projection * glm::lookAt(camera.position, camera.target, camera.up));
}

// The spheres that keep ambient light from the ground and each other (shaders.hpp:
// ambientOcclusion): each rock's part above the ground and each anemone's foot, the largest
// kMaxOccluders of them.
std::vector<glm::vec4> occluders(const World& world) {
    const Obstacles& obstacles = world.obstacles();
    const auto groundAt = [&](const Vec3& p) {
        return obstacles.terrain ? obstacles.terrain->heightAt(p.x, p.y) : -1e30;
    };
    std::vector<glm::vec4> out;
    for (const Rock& rock : obstacles.rocks) {
        // A rock sunk by b shows a cap of height r - b over a disc of radius sqrt(r^2 - b^2): a
        // sphere as high as the cap, sitting on the ground, stands for it.
        const double sunk = std::clamp(groundAt(rock.center) - rock.center.z, 0.0, rock.radius);
        const double cap = rock.radius - sunk;
        if (cap <= 0.0) continue;
        const double radius = 0.5 * (cap + std::sqrt(rock.radius * rock.radius - sunk * sunk));
        out.emplace_back(float(rock.center.x), float(rock.center.y),
                         float(rock.center.z + sunk + cap - radius), float(radius));
    }
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        const FiberDesc& fiber = world.fiberDesc(f);
        if (fiber.look.skin != FiberLook::Skin::Column || fiber.restNodes.size() < 2) continue;
        const double radius = fiber.radii.front();
        const double height = glm::length(fiber.restNodes.back() - fiber.restNodes.front());
        const Vec3 centre = fiber.restNodes.front() + Vec3(0, 0, std::min(radius, 0.5 * height));
        out.emplace_back(glm::vec3(centre), float(radius));
    }
    std::sort(out.begin(), out.end(),
              [](const glm::vec4& a, const glm::vec4& b) { return a.w > b.w; });
    if (out.size() > std::size_t(kMaxOccluders)) out.resize(std::size_t(kMaxOccluders));
    return out;
}

// Per fiber vertex, what the surface shader's pattern and translucency need (shaders.hpp:
// aPattern, aPatternColour, aPatternCells): one interleaved buffer, made once.
struct PatternVertex {
    float kind, cosU, sinU, v;  // the pattern (0: none) and where the vertex is on the skin
    glm::vec3 colour;
    float tipTranslucency, around, along;  // cells around and along the skin
    float variation;
    float mouth;  // a column's (FiberLook::mouth)
};
static_assert(sizeof(PatternVertex) == 12 * sizeof(float));  // tightly packed

std::vector<PatternVertex> patternVertices(const World& world, const skin::Mesh& mesh) {
    std::vector<PatternVertex> out(mesh.positions.size());
    for (FiberId f = 0; f < mesh.fibers.size() && f < world.fiberCount(); ++f) {
        const FiberDesc& desc = world.fiberDesc(f);
        const FiberLook& look = desc.look;
        const auto around = float(std::max(look.patternCells, 1));
        const float along = skin::patternCellsAlong(desc);
        const skin::Mesh::Range& range = mesh.fibers[f];
        for (std::uint32_t v = range.firstVertex; v < range.firstVertex + range.vertexCount; ++v) {
            const glm::vec2 uv = mesh.uvs[v];
            const auto angle = float(2.0 * M_PI) * uv.x;
            out[v] = {
                float(int(look.pattern)),
                std::cos(angle),
                std::sin(angle),
                uv.y,
                glm::vec3(look.patternColour[0], look.patternColour[1], look.patternColour[2]),
                look.tipTranslucency,
                around,
                along,
                look.variation,
                look.mouth};
        }
        // A column's disc centre: (cos, sin) = (0, 0), so that their length across the disc is
        // the distance from its centre over its radius (the shader's mouth).
        if (look.skin == FiberLook::Skin::Column && range.vertexCount > 0) {
            PatternVertex& centre = out[range.firstVertex + range.vertexCount - 1];
            centre.cosU = centre.sinU = 0.0f;
        }
    }
    return out;
}

// Each animal a little lighter or darker than its neighbours (FiberLook::variation), in the
// renderer's copy of the colours only: exports keep one material per look.
std::vector<glm::vec3> variedColours(const World& world, const skin::Mesh& mesh) {
    std::vector<glm::vec3> colours = skin::vertexColours(world, mesh);
    for (FiberId f = 0; f < mesh.fibers.size() && f < world.fiberCount(); ++f) {
        // 0 (no variation, the default) leaves the colour as it is.
        const float shift =
            1.0f + 0.1f * std::sin(float(2.0 * M_PI) * world.fiberDesc(f).look.variation);
        const skin::Mesh::Range& range = mesh.fibers[f];
        for (std::uint32_t v = range.firstVertex; v < range.firstVertex + range.vertexCount; ++v)
            colours[v] *= shift;
    }
    return colours;
}

}  // namespace

Camera frameWorld(const World& world, double aspect) {
    Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    auto grow = [&](Vec3 p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    };
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        for (int i = 0; i < world.nodeCount(f); ++i) grow(world.nodePosition(f, i));
    }
    const Obstacles& obstacles = world.obstacles();
    if (obstacles.terrain) {
        const Terrain& t = *obstacles.terrain;
        grow(Vec3(t.origin, 0.0));
        grow(Vec3(t.origin.x + (t.countX - 1) * t.cellSize,
                  t.origin.y + (t.countY - 1) * t.cellSize, 0.0));
    }
    for (const Rock& rock : obstacles.rocks) {
        grow(rock.center - Vec3(rock.radius));
        grow(rock.center + Vec3(rock.radius));
    }
    if (!(lo.x <= hi.x)) lo = hi = Vec3(0);
    const Vec3 centre = 0.5 * (lo + hi);
    const double radius = std::max(0.5 * glm::length(hi - lo), 1e-3);
    Camera camera;
    camera.fovDegrees = 40.0;
    const double halfFov = glm::radians(camera.fovDegrees) * 0.5 * std::min(aspect, 1.0);
    const double distance = radius / std::sin(halfFov) * 1.1;
    const Vec3 direction = glm::normalize(Vec3(0.0, -1.0, 0.55));
    camera.target = centre;
    camera.position = centre + distance * direction;
    return camera;
}

bool projectToImage(const Camera& camera, int width, int height, Vec3 point, double& px,
                    double& py) {
    double nearPlane = 0.0;
    const glm::mat4 vp = viewProjection(camera, double(width) / height, nearPlane);
    const glm::vec4 clip = vp * glm::vec4(glm::vec3(point), 1.0f);
    if (clip.w <= 0.0f) return false;
    px = (clip.x / clip.w * 0.5 + 0.5) * width;
    py = (0.5 - clip.y / clip.w * 0.5) * height;
    return true;
}

struct Renderer::Impl {
    skin::SkinBuilder skinBuilder;
    skin::Mesh mesh;
    RenderTimings timings;
    int ringVertices = 8;

    // The surfaces' program without and with the shadow lookups (bit 0) and the surface detail
    // (bit 1). Builds, not uniform branches: llvmpipe runs both sides of a branch, so "off"
    // would still pay for what it turns off.
    // Per variant (bit 0: shadows, bit 1: detail) and SurfaceKind; without the detail the three
    // kinds share one program.
    std::array<std::array<GLuint, kSurfaceKinds>, 4> surfacePrograms{};
    GLuint backgroundProgram = 0, lineProgram = 0;
    GLuint emptyVao = 0;
    // Fibers: two shapes (older, newer) of positions and normals; colours and scalars.
    GLuint fiberVao = 0, fiberPositions[2] = {0, 0}, fiberNormals[2] = {0, 0}, fiberColours = 0,
           fiberScalars = 0, fiberIndices = 0, fiberPatterns = 0;
    int newer = 0;
    bool captured = false;
    std::vector<float> scalars;
    float scalarMax = 0.0f;
    bool momentsStale = true;

    // The transmitted moment per vertex (figure 11) of the world's current shape, for the Moment
    // colouring; only when that colouring is drawn.
    void updateMoments(const World& world) {
        scalarMax = 0.0f;
        for (FiberId f = 0; f < world.fiberCount(); ++f) {
            const skin::Mesh::Range& range = mesh.fibers[f];
            const int nodes = world.nodeCount(f);
            const FiberLook::Skin kind = world.fiberDesc(f).look.skin;
            for (std::uint32_t v = 0; v < range.vertexCount; ++v) {
                const int node = skin::vertexNode(kind, nodes, ringVertices, int(v));
                const auto moment = float(world.transmittedMoment(f, node));
                scalars[range.firstVertex + v] = moment;
                scalarMax = std::max(scalarMax, moment);
            }
        }
        glNamedBufferSubData(fiberScalars, 0, GLsizeiptr(scalars.size() * sizeof(float)),
                             scalars.data());
        momentsStale = false;
    }

    std::vector<GpuMesh> ground;       // terrain and rocks
    std::vector<glm::vec4> occluders;  // ambient occlusion's spheres: centre, radius (m)
    std::vector<GpuMesh> fish;         // per carrier (empty when not drawn)
    std::vector<double> fishLength;    // per carrier
    std::unique_ptr<GpuMesh> sphere;

    GLuint lineVao = 0, lineBuffer = 0;
    std::vector<glm::vec3> lines;  // position, colour pairs

    // The sun's shadow map: depth seen from the sun over `shadowCentre` +- `shadowRadius`,
    // which hold everything that can cast or receive a shadow.
    GLuint shadowProgram = 0, shadowFbo = 0, shadowMap = 0;
    glm::vec3 shadowCentre{0.0f};
    float shadowRadius = 1.0f;

    glm::mat4 lightViewProjection() const {
        const glm::vec3 eye = shadowCentre + kSunDirection * (2.0f * shadowRadius);
        const glm::mat4 view = glm::lookAt(eye, shadowCentre, glm::vec3(0, 1, 0));
        const float r = shadowRadius;
        return glm::ortho(-r, r, -r, r, 0.5f * r, 3.5f * r) * view;
    }

    // The uniforms every surface program takes once a frame: the view, the sun's shadow map,
    // the water and the ambient occlusion's spheres.
    void setFrameUniforms(GLuint p, const glm::mat4& viewProjection, const glm::mat4& light,
                          glm::vec3 eye, float time, float fogDensity, float causticScale,
                          float shafts, bool ambientOcclusion) const {
        glUniformMatrix4fv(glGetUniformLocation(p, "uViewProjection"), 1, GL_FALSE,
                           glm::value_ptr(viewProjection));
        glUniformMatrix4fv(glGetUniformLocation(p, "uLightViewProjection"), 1, GL_FALSE,
                           glm::value_ptr(light));
        glUniform1i(glGetUniformLocation(p, "uShadowMap"), 0);
        glUniform3fv(glGetUniformLocation(p, "uEye"), 1, glm::value_ptr(eye));
        glUniform1f(glGetUniformLocation(p, "uTime"), time);
        glUniform1f(glGetUniformLocation(p, "uFogDensity"), fogDensity);
        glUniform1f(glGetUniformLocation(p, "uCausticScale"), causticScale);
        glUniform1f(glGetUniformLocation(p, "uScalarMax"), scalarMax);
        glUniform1f(glGetUniformLocation(p, "uShafts"), shafts);
        const int occluderCount = ambientOcclusion ? int(occluders.size()) : 0;
        glUniform1i(glGetUniformLocation(p, "uOccluderCount"), occluderCount);
        if (occluderCount > 0) {
            glUniform4fv(glGetUniformLocation(p, "uOccluders"), occluderCount,
                         glm::value_ptr(occluders.front()));
        }
        glUniform1f(glGetUniformLocation(p, "uRootShade"), ambientOcclusion ? 1.0f : 0.0f);
    }

    // The ground, the fibers and the fish, each with its pass's program for its kind.
    void drawSurfaces(const SurfacePass& pass, const World& world, double time, float blend,
                      int fibersByScalar) const {
        const glm::mat4 identity(1.0f);
        for (const GpuMesh& m : ground) {
            pass.use(m.surface == kSandSurface ? kSandKind : kPlainKind)
                .set(identity, 0, 0.0f, glm::vec3(1.0f), 1.0f, 0);
            m.draw();
        }
        const SurfaceUniforms& fibers = pass.use(kFiberKind);
        fibers.set(identity, 0, blend, glm::vec3(1.0f), 1.0f, fibersByScalar);
        glUniform1f(fibers.wrap, kFiberWrap);
        glBindVertexArray(fiberVao);
        glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, nullptr);
        const SurfaceUniforms& plain = pass.use(kPlainKind);
        const FlowField& field = world.field();
        for (std::size_t c = 0; c < fish.size() && c < field.carriers.size(); ++c) {
            if (fishLength[c] <= 0.0) continue;
            const CarrierPose pose = field.carrierPose(c, time);
            const auto s = float(fishLength[c]);
            const glm::mat4 model(glm::vec4(glm::vec3(pose.forward) * s, 0.0f),
                                  glm::vec4(glm::vec3(pose.left) * s, 0.0f),
                                  glm::vec4(glm::vec3(pose.up) * s, 0.0f),
                                  glm::vec4(glm::vec3(pose.position), 1.0f));
            plain.set(model, 1, 0.0f, glm::vec3(1.0f), 1.0f, 0);
            fish[c].draw();
        }
    }

    // Depth from the sun into the shadow map. The polygon offset keeps a surface from shadowing
    // itself (acne); the caller's framebuffer and viewport are set again after.
    void drawShadowMap(const World& world, const glm::mat4& light, double time, float blend) {
        glBindFramebuffer(GL_FRAMEBUFFER, shadowFbo);
        glViewport(0, 0, kShadowMapSize, kShadowMapSize);
        glClear(GL_DEPTH_BUFFER_BIT);
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(4.0f, 16.0f);
        glUseProgram(shadowProgram);
        glUniformMatrix4fv(glGetUniformLocation(shadowProgram, "uViewProjection"), 1, GL_FALSE,
                           glm::value_ptr(light));
        glUniform1f(glGetUniformLocation(shadowProgram, "uTime"), float(time));
        drawSurfaces(SurfacePass({shadowProgram, shadowProgram, shadowProgram}), world, time, blend,
                     0);
        glDisable(GL_POLYGON_OFFSET_FILL);
    }

    GLuint snowProgram = 0, snowVao = 0, snowBuffer = 0;
    std::vector<glm::vec3> snow;  // the specks, float32 for upload

    // Marine snow as soft points, blended over what is drawn, behind nothing nearer.
    void drawMarineSnow(std::span<const Vec3> specks, const glm::mat4& vp, glm::vec3 eye,
                        float pointScale, float fogDensity) {
        if (specks.empty()) return;
        snow.assign(specks.begin(), specks.end());
        glNamedBufferData(snowBuffer, GLsizeiptr(snow.size() * sizeof(glm::vec3)), snow.data(),
                          GL_STREAM_DRAW);
        glUseProgram(snowProgram);
        glUniformMatrix4fv(glGetUniformLocation(snowProgram, "uViewProjection"), 1, GL_FALSE,
                           glm::value_ptr(vp));
        glUniform3fv(glGetUniformLocation(snowProgram, "uEye"), 1, glm::value_ptr(eye));
        glUniform1f(glGetUniformLocation(snowProgram, "uPointScale"), pointScale);
        glUniform1f(glGetUniformLocation(snowProgram, "uFogDensity"), fogDensity);
        glEnable(GL_PROGRAM_POINT_SIZE);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        glBindVertexArray(snowVao);
        glDrawArrays(GL_POINTS, 0, GLsizei(snow.size()));
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
        glDisable(GL_PROGRAM_POINT_SIZE);
    }

    Impl(const World& world, const RendererSettings& settings)
        : skinBuilder(world, {settings.ringVertices, settings.threads}),
          ringVertices(settings.ringVertices) {}
};

Renderer::Renderer(const World& world, const RendererSettings& settings)
    : impl_(std::make_unique<Impl>(world, settings)) {
    if (!epoxy_has_gl_extension("GL_ARB_direct_state_access") && epoxy_gl_version() < 45) {
        throw std::runtime_error(
            fmt::format("anemone::render needs OpenGL 4.5; this context has {}.{}",
                        epoxy_gl_version() / 10, epoxy_gl_version() % 10));
    }
    Impl& d = *impl_;
    for (int variant = 0; variant < 4; ++variant) {
        const bool detail = (variant & 2) != 0;
        const std::string defines =
            std::string((variant & 1) != 0 ? "#define ANEMONE_SHADOWS 1\n" : "") +
            (detail ? fmt::format("#define ANEMONE_DETAIL 1\n#define ANEMONE_MAX_OCCLUDERS {}\n",
                                  kMaxOccluders)
                    : std::string());
        for (int kind = 0; kind < kSurfaceKinds; ++kind) {
            const char* own = !detail              ? ""
                              : kind == kSandKind  ? "#define ANEMONE_SAND_DETAIL 1\n"
                              : kind == kFiberKind ? "#define ANEMONE_FIBER_DETAIL 1\n"
                                                   : "";
            d.surfacePrograms[std::size_t(variant)][std::size_t(kind)] =
                !detail && kind > 0
                    ? d.surfacePrograms[std::size_t(variant)][0]
                    : link(glsl::kSurfaceVertex, glsl::kSurfaceFragment, (defines + own).c_str());
        }
    }
    d.backgroundProgram =
        link(glsl::kBackgroundVertex, glsl::kBackgroundFragment, "#define ANEMONE_DETAIL 1\n");
    d.lineProgram = link(glsl::kLineVertex, glsl::kLineFragment);
    glCreateVertexArrays(1, &d.emptyVao);

    d.mesh = d.skinBuilder.build(world);
    const GLbitfield dynamic = GL_DYNAMIC_STORAGE_BIT;
    for (int k = 0; k < 2; ++k) {
        d.fiberPositions[k] = makeBuffer(d.mesh.positions, dynamic);
        d.fiberNormals[k] = makeBuffer(d.mesh.normals, dynamic);
    }
    d.fiberColours = makeBuffer(variedColours(world, d.mesh));
    d.fiberPatterns = makeBuffer(patternVertices(world, d.mesh));
    d.scalars.assign(d.mesh.positions.size(), 0.0f);
    d.fiberScalars = makeBuffer(d.scalars, dynamic);
    d.fiberIndices = makeBuffer(d.mesh.indices);
    glCreateVertexArrays(1, &d.fiberVao);
    describeSurfaceAttributes(d.fiberVao);
    glVertexArrayVertexBuffer(d.fiberVao, 4, d.fiberColours, 0, kVec3);
    glVertexArrayVertexBuffer(d.fiberVao, 5, d.fiberScalars, 0, kFloat);
    // The pattern's attributes, 6 to 9 on binding 6; other meshes leave them off, which reads
    // as (0, 0, 0, 1): no pattern, opaque, no mouth.
    for (GLuint a = 6; a <= 9; ++a) {
        glEnableVertexArrayAttrib(d.fiberVao, a);
        glVertexArrayAttribBinding(d.fiberVao, a, 6);
    }
    glVertexArrayAttribFormat(d.fiberVao, 6, 4, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribFormat(d.fiberVao, 7, 3, GL_FLOAT, GL_FALSE, 4 * kFloat);
    glVertexArrayAttribFormat(d.fiberVao, 8, 4, GL_FLOAT, GL_FALSE, 7 * kFloat);
    glVertexArrayAttribFormat(d.fiberVao, 9, 1, GL_FLOAT, GL_FALSE, 11 * kFloat);
    glVertexArrayVertexBuffer(d.fiberVao, 6, d.fiberPatterns, 0, sizeof(PatternVertex));
    glVertexArrayElementBuffer(d.fiberVao, d.fiberIndices);

    // What can cast or receive a shadow: the fibers wherever they can bend to (their rest box,
    // widened by its height), the ground and rocks, and the fish along their paths.
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    const auto extend = [&](glm::vec3 p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    };
    for (const glm::vec3& p : d.mesh.positions) extend(p);
    if (!d.mesh.positions.empty()) {
        const float reach = hi.z - lo.z;
        extend(lo - glm::vec3(reach, reach, 0.0f));
        extend(hi + glm::vec3(reach, reach, 0.0f));
    }
    const Obstacles& obstacles = world.obstacles();
    const auto addGround = [&](const scenery::ColouredMesh& mesh, float surface) {
        for (const glm::vec3& p : mesh.positions) extend(p);
        d.ground.emplace_back(mesh).surface = surface;
    };
    if (obstacles.terrain) addGround(scenery::terrainMesh(*obstacles.terrain), kSandSurface);
    for (const Rock& rock : obstacles.rocks) addGround(scenery::rockMesh(rock), kPlainSurface);
    d.occluders = occluders(world);
    const FlowField& field = world.field();
    for (std::size_t c = 0; c < field.carriers.size(); ++c) {
        const Carrier& carrier = field.carriers[c];
        d.fish.emplace_back(scenery::fishMesh(carrier.look));
        d.fishLength.push_back(scenery::fishLength(carrier.look, world));
        if (d.fishLength.back() <= 0.0) continue;
        for (int k = 0; k <= 64; ++k) {
            extend(glm::vec3(field.carrierPose(c, field.animationLength() * k / 64.0).position));
        }
    }
    if (!(lo.x <= hi.x)) lo = hi = glm::vec3(0.0f);
    d.shadowCentre = 0.5f * (lo + hi);
    d.shadowRadius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
    d.shadowProgram = link(glsl::kSurfaceVertex, glsl::kDepthOnlyFragment);
    glCreateTextures(GL_TEXTURE_2D, 1, &d.shadowMap);
    glTextureStorage2D(d.shadowMap, 1, GL_DEPTH_COMPONENT32F, kShadowMapSize, kShadowMapSize);
    glTextureParameteri(d.shadowMap, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(d.shadowMap, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(d.shadowMap, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(d.shadowMap, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTextureParameteri(d.shadowMap, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTextureParameteri(d.shadowMap, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glCreateFramebuffers(1, &d.shadowFbo);
    glNamedFramebufferTexture(d.shadowFbo, GL_DEPTH_ATTACHMENT, d.shadowMap, 0);
    glNamedFramebufferDrawBuffer(d.shadowFbo, GL_NONE);
    glNamedFramebufferReadBuffer(d.shadowFbo, GL_NONE);
    d.sphere = std::make_unique<GpuMesh>(scenery::sphereMesh(2));

    d.snowProgram = link(glsl::kSnowVertex, glsl::kSnowFragment);
    glCreateBuffers(1, &d.snowBuffer);
    glCreateVertexArrays(1, &d.snowVao);
    glEnableVertexArrayAttrib(d.snowVao, 0);
    glVertexArrayAttribFormat(d.snowVao, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(d.snowVao, 0, 0);
    glVertexArrayVertexBuffer(d.snowVao, 0, d.snowBuffer, 0, kVec3);

    glCreateBuffers(1, &d.lineBuffer);
    glCreateVertexArrays(1, &d.lineVao);
    for (GLuint a = 0; a < 2; ++a) {
        glEnableVertexArrayAttrib(d.lineVao, a);
        glVertexArrayAttribFormat(d.lineVao, a, 3, GL_FLOAT, GL_FALSE, a * kVec3);
        glVertexArrayAttribBinding(d.lineVao, a, 0);
    }
}

Renderer::~Renderer() {
    Impl& d = *impl_;
    const GLuint buffers[] = {d.fiberPositions[0], d.fiberPositions[1], d.fiberNormals[0],
                              d.fiberNormals[1],   d.fiberColours,      d.fiberScalars,
                              d.fiberIndices,      d.lineBuffer,        d.snowBuffer,
                              d.fiberPatterns};
    glDeleteBuffers(10, buffers);
    const GLuint arrays[] = {d.fiberVao, d.emptyVao, d.lineVao, d.snowVao};
    glDeleteVertexArrays(4, arrays);
    for (std::size_t variant = 0; variant < d.surfacePrograms.size(); ++variant) {
        const bool detail = (variant & 2) != 0;
        for (std::size_t kind = 0; kind < (detail ? std::size_t(kSurfaceKinds) : 1); ++kind)
            glDeleteProgram(d.surfacePrograms[variant][kind]);
    }
    glDeleteProgram(d.backgroundProgram);
    glDeleteProgram(d.lineProgram);
    glDeleteProgram(d.snowProgram);
    glDeleteProgram(d.shadowProgram);
    glDeleteFramebuffers(1, &d.shadowFbo);
    glDeleteTextures(1, &d.shadowMap);
}

const RenderTimings& Renderer::timings() const {
    return impl_->timings;
}
std::uint64_t Renderer::fiberVertexCount() const {
    return impl_->mesh.positions.size();
}
std::uint64_t Renderer::fiberTriangleCount() const {
    return impl_->mesh.indices.size() / 3;
}

void Renderer::capture(const World& world) {
    Impl& d = *impl_;
    const auto start = Clock::now();
    d.skinBuilder.update(world, d.mesh);
    const int slot = d.captured ? 1 - d.newer : d.newer;
    const auto bytes = GLsizeiptr(d.mesh.positions.size() * sizeof(glm::vec3));
    for (int k : {slot, d.captured ? slot : 1 - slot}) {
        glNamedBufferSubData(d.fiberPositions[k], 0, bytes, d.mesh.positions.data());
        glNamedBufferSubData(d.fiberNormals[k], 0, bytes, d.mesh.normals.data());
    }
    d.newer = slot;
    d.captured = true;
    glVertexArrayVertexBuffer(d.fiberVao, 0, d.fiberPositions[1 - d.newer], 0, kVec3);
    glVertexArrayVertexBuffer(d.fiberVao, 1, d.fiberPositions[d.newer], 0, kVec3);
    glVertexArrayVertexBuffer(d.fiberVao, 2, d.fiberNormals[1 - d.newer], 0, kVec3);
    glVertexArrayVertexBuffer(d.fiberVao, 3, d.fiberNormals[d.newer], 0, kVec3);

    d.momentsStale = true;
    d.timings.skinMs = msSince(start);
}

void Renderer::draw(const World& world, const Camera& camera, int width, int height, double blend,
                    double time, const DrawOptions& options) {
    Impl& d = *impl_;
    if (!d.captured) capture(world);
    const auto start = Clock::now();
    if (options.colouring == FiberColouring::Moment && d.momentsStale) d.updateMoments(world);
    double nearPlane = 0.0;
    const glm::mat4 vp = viewProjection(camera, double(width) / std::max(height, 1), nearPlane);
    const glm::vec3 eye(camera.position);
    const auto t = float(time);
    const float blendFactor = float(std::clamp(blend, 0.0, 1.0));
    const int fibersByScalar = options.colouring == FiberColouring::Moment ? 1 : 0;

    // The sun's view first, into the shadow map; then the caller's framebuffer again.
    const glm::mat4 light = d.lightViewProjection();
    if (options.shadows) {
        GLint target = 0;
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_TRUE);
        d.drawShadowMap(world, light, time, blendFactor);
        glBindFramebuffer(GL_FRAMEBUFFER, GLuint(target));
    }

    glViewport(0, 0, width, height);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    // The water behind everything.
    glUseProgram(d.backgroundProgram);
    const glm::mat4 inverse = glm::inverse(vp);
    glUniformMatrix4fv(glGetUniformLocation(d.backgroundProgram, "uInverseViewProjection"), 1,
                       GL_FALSE, glm::value_ptr(inverse));
    glUniform3fv(glGetUniformLocation(d.backgroundProgram, "uEye"), 1, glm::value_ptr(eye));
    const float shafts = options.detail ? 1.0f : 0.0f;  // the background's one uniform branch
    glUniform1f(glGetUniformLocation(d.backgroundProgram, "uTime"), t);
    glUniform1f(glGetUniformLocation(d.backgroundProgram, "uShafts"), shafts);
    glDepthMask(GL_FALSE);
    glBindVertexArray(d.emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDepthMask(GL_TRUE);

    const SurfacePass pass(
        d.surfacePrograms[std::size_t((options.shadows ? 1 : 0) + (options.detail ? 2 : 0))]);
    const double viewDistance = std::max(glm::length(camera.target - camera.position), 1e-6);
    const float fogDensity =
        options.fogDensity >= 0.0f ? options.fogDensity : float(0.35 / viewDistance);
    glBindTextureUnit(0, d.shadowMap);
    for (const GLuint p : pass.programs) {
        glUseProgram(p);
        d.setFrameUniforms(p, vp, light, eye, t, fogDensity, float(30.0 / viewDistance), shafts,
                           options.ambientOcclusion);
    }
    d.drawSurfaces(pass, world, time, blendFactor, fibersByScalar);
    const FlowField& field = world.field();
    const glm::mat4 identity(1.0f);

    // A speck 0.15 % of the distance to the subject across: about 1.3 pixels there at 720 rows.
    const double pixelsPerRadian = height / (2.0 * std::tan(glm::radians(camera.fovDegrees) / 2.0));
    d.drawMarineSnow(options.marineSnow, vp, eye, float(0.0015 * viewDistance * pixelsPerRadian),
                     fogDensity);
    const SurfaceUniforms& surface = pass.use(kPlainKind);  // the gizmos

    if (options.singularities) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        for (std::size_t i = 0; i < field.singularities.size(); ++i) {
            const Singularity& s = field.singularities[i];
            if (s.kind == SingularityKind::Directional) continue;
            const double phi = s.phi.at(time);
            const double core = std::sqrt(std::abs(phi) / std::max(s.phiMax.at(time), 1e-30));
            // The core radius, kept visible however small or large it is.
            const double radius = std::clamp(core, 0.01, 0.2) * 0.5;
            const bool source = (s.kind == SingularityKind::Source) == (phi >= 0.0);
            glm::vec3 tint =
                s.kind == SingularityKind::Whirlwind
                    ? glm::vec3(0.2f, 0.9f, 0.3f)
                    : (source ? glm::vec3(1.0f, 0.25f, 0.15f) : glm::vec3(0.2f, 0.4f, 1.0f));
            const bool highlighted = int(i) == options.highlightSingularity;
            if (highlighted) tint = glm::mix(tint, glm::vec3(1.0f), 0.5f);
            const glm::mat4 model =
                glm::scale(glm::translate(identity, glm::vec3(field.centerAt(i, time))),
                           glm::vec3(float(radius)));
            surface.set(model, 0, 0.0f, tint, highlighted ? 0.8f : 0.5f, 0);
            d.sphere->draw();
        }
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
    }

    if (options.fieldArrows) {
        // A 24 x 24 grid of arrows over the fibers' extent, length and colour by speed.
        d.lines.clear();
        Camera framing = frameWorld(world, 1.0);
        const Vec3 centre = framing.target;
        const double half = std::max(glm::length(framing.position - framing.target) * 0.35, 0.05);
        const FieldSnapshot snapshot = field.snapshot(time);
        constexpr int kGrid = 24;
        std::vector<std::pair<Vec3, Vec3>> samples;
        double fastest = 0.0;
        for (int j = 0; j < kGrid; ++j) {
            for (int i = 0; i < kGrid; ++i) {
                const Vec3 at(centre.x + half * (2.0 * (i + 0.5) / kGrid - 1.0),
                              centre.y + half * (2.0 * (j + 0.5) / kGrid - 1.0),
                              options.fieldPlaneHeight);
                const Vec3 v = sampleVelocity(snapshot, at);
                samples.emplace_back(at, v);
                fastest = std::max(fastest, glm::length(v));
            }
        }
        const double cell = 2.0 * half / kGrid;
        for (const auto& [at, v] : samples) {
            const double speed = glm::length(v);
            if (speed <= 0.0 || fastest <= 0.0) continue;
            const double s = speed / fastest;
            const Vec3 dir = v / speed, tip = at + dir * cell * 0.9 * std::sqrt(s);
            Vec3 side = glm::cross(dir, Vec3(0, 0, 1));
            if (glm::length(side) < 1e-6) side = Vec3(1, 0, 0);
            side = glm::normalize(side);
            const glm::vec3 colour(float(s), float(0.9 - 0.6 * s), float(1.0 - s));
            const double head = cell * 0.25 * std::sqrt(s);
            for (const auto& [a, b] :
                 {std::pair{at, tip}, std::pair{tip, tip - dir * head + side * head * 0.5},
                  std::pair{tip, tip - dir * head - side * head * 0.5}}) {
                d.lines.insert(d.lines.end(), {glm::vec3(a), colour, glm::vec3(b), colour});
            }
        }
        if (!d.lines.empty()) {
            glDeleteBuffers(1, &d.lineBuffer);
            glCreateBuffers(1, &d.lineBuffer);
            glNamedBufferStorage(d.lineBuffer, GLsizeiptr(d.lines.size() * sizeof(glm::vec3)),
                                 d.lines.data(), 0);
            glVertexArrayVertexBuffer(d.lineVao, 0, d.lineBuffer, 0, 2 * kVec3);
            glUseProgram(d.lineProgram);
            glUniformMatrix4fv(glGetUniformLocation(d.lineProgram, "uViewProjection"), 1, GL_FALSE,
                               glm::value_ptr(vp));
            glBindVertexArray(d.lineVao);
            glDrawArrays(GL_LINES, 0, GLsizei(d.lines.size() / 2));
        }
    }
    glBindVertexArray(0);
    glFinish();
    d.timings.drawMs = msSince(start);
}

}  // namespace anemone::render
