// The renderer (anemone::render): OpenGL 4.5 core through epoxy, drawing a world's fiber skins,
// the sea floor, rocks and fish with an underwater look (depth fog to blue-green, caustics from
// above, soft light), into whatever framebuffer is bound: a window's, or an offscreen one from a
// context made with no display at all (EGL surfaceless, e.g. Mesa llvmpipe on a machine with no
// GPU). The solver's 50 ms steps are blended for 30 or 60 fps output: capture() after each step,
// draw() at any fraction between the last two captures.
#pragma once

#include <anemone/world.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace anemone::render {

struct Camera {
    Vec3 position{0, -2, 1};
    Vec3 target{0, 0, 0};
    Vec3 up{0, 0, 1};
    double fovDegrees = 45.0;  ///< vertical
};

/// A camera looking at everything the world holds (fibers, terrain, rocks) from the front
/// (-y) and above, far enough for all of it to be in view.
[[nodiscard]] Camera frameWorld(const World& world, double aspect);

/// Where a world-space point lands in a width x height image (pixels, y down); false when it
/// is behind the camera.
bool projectToImage(const Camera& camera, int width, int height, Vec3 point, double& px,
                    double& py);

/// Top row first, RGBA8.
struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};
/// Writes a PNG in full or not at all (a temporary file beside it, then renamed). False with the
/// reason on failure.
bool writePng(const Image& image, const std::filesystem::path& path, std::string& error);

/// An OpenGL 4.5 core context with no window and no display: EGL on Mesa's surfaceless platform.
/// Throws std::runtime_error saying what is missing when none can be made.
class OffscreenContext {
public:
    OffscreenContext();
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;
    /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile)".
    [[nodiscard]] std::string description() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// An offscreen colour + depth target, multisampled when samples > 1, resolved by read().
/// Needs a current context.
class Framebuffer {
public:
    Framebuffer(int width, int height, int samples = 4);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;
    void bind();
    [[nodiscard]] Image read();
    [[nodiscard]] int width() const { return width_; }
    [[nodiscard]] int height() const { return height_; }

private:
    int width_, height_, samples_;
    unsigned drawFbo_ = 0, colour_ = 0, depth_ = 0, resolveFbo_ = 0, resolveColour_ = 0;
};

enum class FiberColouring {
    Look,    ///< the species' colours (FiberLook)
    Moment,  ///< the transmitted moment |M| at each node, blue (0) to red (the largest), fig. 11
};

ANEMONE_EXHAUSTIVE_NAMES_BEGIN
constexpr std::string_view nameOf(FiberColouring v) {
    switch (v) {
        case FiberColouring::Look:
            return "look";
        case FiberColouring::Moment:
            return "moment";
    }
    return {};
}
ANEMONE_EXHAUSTIVE_NAMES_END

struct DrawOptions {
    FiberColouring colouring = FiberColouring::Look;
    bool singularities = false;     ///< spheres at the local singularities (red Source, blue Hole,
                                    ///< green Whirlwind), as the paper's figure 1
    bool fieldArrows = false;       ///< the field as arrows on a horizontal plane
    double fieldPlaneHeight = 0.0;  ///< m
    int highlightSingularity = -1;  ///< drawn brighter (the viewer's selection)
    /// Fog, 1/m; 0 = clear water; negative = scaled to the view: 0.35 over the distance from the
    /// camera to its target, so any scene's subject is seen through the same water.
    float fogDensity = -1.0f;
    /// The sun's shadows (a shadow map): fibers, rocks, terrain and fish cast them and receive
    /// them. Off is the cheaper look (one pass less), as before shadows were drawn.
    bool shadows = true;
    /// The surface detail the shader draws: species patterns and translucent tentacle tips
    /// (FiberLook), sand ripples with stones and bits of shell on the terrain, and shafts of
    /// sunlight in the water. Off, with shadows off, is the cheaper look of the renderer before
    /// them (docs/rendering.md gives both costs).
    bool detail = true;
    /// With the detail: ambient occlusion, the water's light that rocks and anemone feet keep
    /// from the sand and each other, and the shade at the roots of tentacles and blades.
    bool ambientOcclusion = true;
    /// Marine snow (anemone/marine_snow.hpp): specks drawn at these positions, m; empty = none.
    std::span<const Vec3> marineSnow;
};

/// Milliseconds spent in the last capture() and draw().
struct RenderTimings {
    double skinMs = 0.0;  ///< skin rebuild and upload
    double drawMs = 0.0;  ///< issuing and finishing the draw (glFinish); with the Moment
                          ///< colouring, also gathering the moments
};

struct RendererSettings {
    int ringVertices = 8;  ///< vertices around a tube
    int threads = 0;       ///< for the skin; 0 = all cores
};

/// Draws one world. Construct and use with a current GL 4.5 context; the world must keep its
/// fibers (the renderer reads their descriptions and shapes, never changes them).
class Renderer {
public:
    Renderer(const World& world, const RendererSettings& settings = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Takes the world's current shape as the newest state; the one before becomes the older.
    /// The first capture fills both.
    void capture(const World& world);
    /// Draws into the bound framebuffer (width x height). `blend` in [0, 1] goes from the older
    /// capture to the newest; `time` (s) places the fish, the singularities and the caustics.
    void draw(const World& world, const Camera& camera, int width, int height, double blend,
              double time, const DrawOptions& options = {});
    [[nodiscard]] const RenderTimings& timings() const;
    /// Vertices and triangles of the fiber skins.
    [[nodiscard]] std::uint64_t fiberVertexCount() const;
    [[nodiscard]] std::uint64_t fiberTriangleCount() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace anemone::render
