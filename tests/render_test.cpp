// The renderer, offscreen (EGL surfaceless, Mesa llvmpipe here and in CI), checked on its
// pixels: something is drawn, tentacles are where the scene puts them, a Source and a Hole bend
// them to opposite sides of the image, and two runs give the same image.
#include <anemone/marine_snow.hpp>
#include <anemone/model.hpp>
#include <anemone/render.hpp>
#include <anemone/scene.hpp>
#include <anemone/skin.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <filesystem>
#include <memory>
#include <optional>

namespace anemone {
namespace {

const std::filesystem::path kSource = ANEMONE_SOURCE_DIR;
constexpr int kWidth = 240, kHeight = 180;

// One context for the whole suite: making one costs a few milliseconds but Mesa keeps
// per-process state, so this is also what a host does.
render::OffscreenContext& context() {
    static render::OffscreenContext c;
    return c;
}

Scene loadScene(const char* name) {
    SceneLoadResult r = loadSceneFile(kSource / "scenes" / name);
    if (!r.scene) throw std::runtime_error(fmt::format("{} does not load", name));
    return std::move(*r.scene);
}

// A front view of the figure-12 fiber (22 nodes from z = 0 to 105).
render::Camera figure12Camera() {
    render::Camera c;
    c.position = {0, -260, 55};
    c.target = {0, 0, 55};
    c.fovDegrees = 40;
    return c;
}

// One frame of `world` as it is now, drawn with `options`.
// `world` drawn at its time, or at `time` (s) for what the renderer moves by itself (fish).
render::Image drawWith(const World& world, const render::Camera& camera,
                       const render::DrawOptions& options = {}, int samples = 1, int width = kWidth,
                       int height = kHeight, double time = -1.0) {
    context();
    render::Framebuffer target(width, height, samples);
    render::Renderer renderer(world);
    renderer.capture(world);
    target.bind();
    renderer.draw(world, camera, width, height, 1.0, time >= 0.0 ? time : world.time(), options);
    return target.read();
}

// The world stepped to `seconds`, then drawn, without the surface detail, whose light shafts
// drift with time: the water behind is then the same at every time (emptyWater).
render::Image renderWorld(World& world, const render::Camera& camera, double seconds,
                          int samples = 1) {
    while (world.time() < seconds - 1e-9) world.step();
    render::DrawOptions options;
    options.detail = false;
    return drawWith(world, camera, options, samples);
}

// The water alone, seen by the figure-12 camera: what fiber pixels differ from.
const render::Image& emptyWater() {
    static const render::Image image = [] {
        World empty;
        return renderWorld(empty, figure12Camera(), 0.0);
    }();
    return image;
}

bool isFiber(const render::Image& image, int x, int y) {
    const std::size_t i = 4 * (std::size_t(y) * image.width + x);
    const render::Image& water = emptyWater();
    int difference = 0;
    for (int c = 0; c < 3; ++c) difference += std::abs(int(image.rgba[i + c]) - water.rgba[i + c]);
    return difference > 30;
}

struct Blob {
    int count = 0;
    double meanX = 0.0, meanY = 0.0;
};
Blob fiberPixels(const render::Image& image) {
    Blob b;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            if (!isFiber(image, x, y)) continue;
            ++b.count;
            b.meanX += x;
            b.meanY += y;
        }
    }
    if (b.count > 0) {
        b.meanX /= b.count;
        b.meanY /= b.count;
    }
    return b;
}

TEST(Render, ContextIsOpenGl45WithNoDisplay) {
    EXPECT_NE(context().description().find("OpenGL 4.5"), std::string::npos)
        << context().description();
}

TEST(Render, DrawsTheFiberWhereTheSceneHasIt) {
    Scene scene = loadScene("fig12-source.toml");
    scene.world.field.singularities.clear();  // at rest: straight up from the origin
    World world(scene.world);
    const render::Image image = renderWorld(world, figure12Camera(), 0.0);
    ASSERT_EQ(image.rgba.size(), std::size_t(kWidth * kHeight * 4));
    const Blob b = fiberPixels(image);
    EXPECT_GT(b.count, 200) << "no fiber pixels";
    // Each node is drawn where it projects, and the water beside it is left alone.
    for (int node : {1, 11, 20}) {
        double px = 0.0, py = 0.0;
        ASSERT_TRUE(render::projectToImage(figure12Camera(), kWidth, kHeight,
                                           world.nodePosition(0, node), px, py));
        EXPECT_TRUE(isFiber(image, int(px), int(py))) << "node " << node;
        EXPECT_FALSE(isFiber(image, int(px) + 20, int(py))) << "node " << node;
        EXPECT_NEAR(b.meanX, px, 3.0);
    }
    // And the image is not one colour: water above is lighter than below.
    const auto luma = [&](int x, int y) {
        const std::uint8_t* p = image.rgba.data() + 4 * (std::size_t(y) * kWidth + x);
        return int(p[0]) + p[1] + p[2];
    };
    EXPECT_GT(luma(5, 2), luma(5, kHeight - 3) + 20);
}

TEST(Render, SourceAndHoleBendTheFiberToOppositeSides) {
    // fig12-source pushes the tip away from (40, 0, 80): to the left; fig12-hole pulls it
    // towards (60, 0, 80): to the right.
    World source(loadScene("fig12-source.toml").world);
    World hole(loadScene("fig12-hole.toml").world);
    const Blob s = fiberPixels(renderWorld(source, figure12Camera(), 10.0));
    const Blob h = fiberPixels(renderWorld(hole, figure12Camera(), 10.0));
    ASSERT_GT(s.count, 100);
    ASSERT_GT(h.count, 100);
    const double middle = kWidth / 2.0;
    EXPECT_LT(s.meanX, middle - 8.0);
    EXPECT_GT(h.meanX, middle + 8.0);
}

TEST(Render, TwoRunsGiveTheSameImage) {
    const auto once = [] {
        World world(loadScene("reef.toml").world);
        render::Camera camera = render::frameWorld(world, double(kWidth) / kHeight);
        return renderWorld(world, camera, 1.0, 4);
    };
    const render::Image a = once(), b = once();
    EXPECT_EQ(a.rgba, b.rgba);
}

TEST(Render, BlendsBetweenTheLastTwoSteps) {
    World world(loadScene("fig12-source.toml").world);
    context();
    render::Framebuffer target(kWidth, kHeight, 1);
    render::Renderer renderer(world);
    renderer.capture(world);
    for (int k = 0; k < 3; ++k) world.step();  // a step early on, while the fiber moves fast
    renderer.capture(world);
    const auto drawAt = [&](double blend) {
        target.bind();
        renderer.draw(world, figure12Camera(), kWidth, kHeight, blend, world.time());
        return fiberPixels(target.read());
    };
    const Blob older = drawAt(0.0), half = drawAt(0.5), newer = drawAt(1.0);
    // The Source pushes the fiber left; halfway is between the two states.
    EXPECT_LT(newer.meanX, older.meanX);
    EXPECT_LT(half.meanX, older.meanX);
    EXPECT_GT(half.meanX, newer.meanX);
}

TEST(Render, MarineSnowDrawsLightSpecksInTheWater) {
    Scene scene = loadScene("fig12-source.toml");
    World world(scene.world);
    MarineSnow snow(marineSnowAround(world, 4000));
    snow.advanceTo(world.field(), 1.0);
    render::DrawOptions withSnow;
    withSnow.marineSnow = snow.positions();
    const render::Image without = drawWith(world, figure12Camera(), {}),
                        with = drawWith(world, figure12Camera(), withSnow);
    int lighter = 0, darker = 0;
    for (std::size_t i = 0; i < with.rgba.size(); i += 4) {
        int difference = 0;
        for (int c = 0; c < 3; ++c) difference += int(with.rgba[i + c]) - int(without.rgba[i + c]);
        lighter += difference > 30;
        darker += difference < -30;
    }
    // Hundreds of specks a few pixels wide, all of them pale: nothing gets darker.
    EXPECT_GT(lighter, 300);
    EXPECT_EQ(darker, 0);
}

// A rock held up over flat sand: its shadow falls on the sand along the sun's rays.
// A smooth rock of radius 0.15 m with its centre at `height` over 3 m of flat sand, and a camera
// in front of it, above.
struct RockOnSand {
    Rock rock;
    World world;
    render::Camera camera;
};
RockOnSand rockOnSand(double height) {
    WorldDesc desc;
    TerrainParams flat;
    flat.amplitude = 0.0;
    flat.sizeX = flat.sizeY = 3.0;
    desc.obstacles.terrain = makePerlinTerrain(flat);
    Rock rock;
    rock.center = {0, 0, height};
    rock.radius = 0.15;
    rock.roughness = 0.0;
    desc.obstacles.rocks.push_back(rock);
    render::Camera camera;
    camera.position = {0, -2.2, 1.4};
    camera.target = {0, -0.1, 0.1};
    camera.fovDegrees = 45;
    return {rock, World(desc), camera};
}

// The luminance of the pixel where `camera` sees `point`.
double luminanceAt(const render::Image& image, const render::Camera& camera, Vec3 point) {
    double x = 0.0, y = 0.0;
    EXPECT_TRUE(render::projectToImage(camera, image.width, image.height, point, x, y));
    const std::size_t i = 4 * (std::size_t(y) * image.width + std::size_t(x));
    return 0.2126 * image.rgba[i] + 0.7152 * image.rgba[i + 1] + 0.0722 * image.rgba[i + 2];
}

TEST(Render, ARockShadowsTheSandUnderTheSun) {
    const RockOnSand held = rockOnSand(0.5);
    const Rock& rock = held.rock;
    const render::Camera& camera = held.camera;
    render::DrawOptions options;
    options.fogDensity = 0.0f;
    const render::Image shadowed = drawWith(held.world, camera, options);
    options.shadows = false;
    const render::Image lit = drawWith(held.world, camera, options);
    const auto luminance = [](const render::Image& image, Vec3 point, const render::Camera& c) {
        return luminanceAt(image, c, point);
    };
    // Where the ray from the sun through the rock's centre meets the sand, and a point of the
    // sand as far to the other side, out of every shadow.
    const Vec3 sun = glm::normalize(Vec3(0.25, 0.35, 1.0));
    const Vec3 inShadow = rock.center - sun * (rock.center.z / sun.z);
    const Vec3 inLight(-inShadow.x, -inShadow.y - 0.4, 0.0);
    const double dark = luminance(shadowed, inShadow, camera);
    EXPECT_LT(dark, luminance(lit, inShadow, camera) - 20.0)
        << "the sand in the rock's shadow is not darker with shadows on";
    // The sand in the sun is untouched: no surface shadows itself (no "acne").
    for (double x = -1.0; x <= 1.0; x += 0.25) {
        const Vec3 sand(x, -0.6, 0.0);
        EXPECT_NEAR(luminance(shadowed, sand, camera), luminance(lit, sand, camera), 1.0)
            << "the sand in the sun at x = " << x << " changed";
    }
    EXPECT_NEAR(luminance(shadowed, inLight, camera), luminance(lit, inLight, camera), 1.0)
        << "the sand in the sun changed";
}

// Ambient occlusion: the sand just beside a rock that sits in it gets less of the water's light
// than with the occlusion off, the rock's own top none less, and sand a metre away the same.
TEST(Render, ARockKeepsTheWatersLightFromTheSandBesideIt) {
    const RockOnSand sitting = rockOnSand(0.08);
    const Rock& rock = sitting.rock;
    render::DrawOptions options;
    options.fogDensity = 0.0f;
    options.shadows = false;  // the sun's light alone is not what changes
    const render::Image occluded = drawWith(sitting.world, sitting.camera, options);
    options.ambientOcclusion = false;
    const render::Image open = drawWith(sitting.world, sitting.camera, options);
    if (const char* dump = std::getenv("ANEMONE_DUMP_OCCLUSION")) {
        std::string e;
        render::writePng(occluded, dump, e);
    }
    const auto luminance = [&](const render::Image& image, Vec3 point) {
        return luminanceAt(image, sitting.camera, point);
    };
    const Vec3 beside(0.0, -0.17, 0.0), top(0.0, 0.0, rock.center.z + rock.radius);
    const double darker = luminance(open, beside) - luminance(occluded, beside);
    EXPECT_GT(darker, 5.0) << "the sand beside the rock is not darker with ambient occlusion";
    EXPECT_NEAR(luminance(occluded, top), luminance(open, top), 1.0) << "the rock's top";
    for (const Vec3 far : {Vec3(1.0, -0.5, 0.0), Vec3(-1.0, -0.5, 0.0), Vec3(0.0, -1.0, 0.0)}) {
        EXPECT_NEAR(luminance(occluded, far), luminance(open, far), 1.5) << "sand far away";
    }
    RecordProperty("darkerBeside", std::to_string(darker));
    std::printf("ambient occlusion: the sand beside the rock %.1f grey levels darker\n", darker);
}

// A fish's pectoral fin rows up and down three times a second while the fish holds still: seen
// from its side, the fin's pixels behind its gills are higher at a twelfth of a second (the
// beat's top) than at a quarter (its bottom), and the dorsal fin's stay where they were.
TEST(Render, AFishsPectoralFinBeats) {
    WorldDesc desc;
    Carrier fish;
    fish.name = "fish";
    fish.look.length = 1.0;
    fish.look.bodyColour = {0.1f, 0.2f, 0.8f};
    fish.look.finColour = {1.0f, 0.9f, 0.0f};
    desc.field.carriers.push_back(fish);
    World world(desc);
    render::Camera camera;
    camera.position = {0, -2.0, 0};
    camera.target = {0, 0, 0};
    camera.fovDegrees = 40;
    render::DrawOptions options;
    options.fogDensity = 0.0f;
    options.shadows = false;
    // The mean row of the fins' yellow pixels (lit or in shade: red and green well above blue,
    // unlike the blue body and the water) between two x of the fish's (its frame is the world's
    // here: nose at +x, up +z), below or above its middle.
    const auto finRow = [&](double t, double x0, double x1, bool below) {
        const render::Image image = drawWith(world, camera, options, 1, kWidth, kHeight, t);
        if (const char* dump = std::getenv("ANEMONE_DUMP_FISH")) {
            std::string e;
            render::writePng(image, dump, e);
        }
        double from = 0, to = 0, middle = 0, unused = 0;
        EXPECT_TRUE(render::projectToImage(camera, kWidth, kHeight, {x0, 0, 0}, from, middle));
        EXPECT_TRUE(render::projectToImage(camera, kWidth, kHeight, {x1, 0, 0}, to, unused));
        double rows = 0.0, count = 0.0;
        for (int y = 0; y < kHeight; ++y) {
            if (below != (y > middle)) continue;
            for (int x = int(from); x <= int(to); ++x) {
                const std::size_t i = 4 * (std::size_t(y) * kWidth + std::size_t(x));
                if (image.rgba[i] > image.rgba[i + 2] + 40 &&
                    image.rgba[i + 1] > image.rgba[i + 2] + 40) {
                    rows += y;
                    ++count;
                }
            }
        }
        EXPECT_GT(count, 20.0) << "no fin between x = " << x0 << " and " << x1;
        return rows / std::max(count, 1.0);
    };
    const double up = finRow(1.0 / 12.0, 0.08, 0.24, true),
                 down = finRow(3.0 / 12.0, 0.08, 0.24, true);
    EXPECT_GT(down - up, 3.0) << "the pectoral fin did not move down (rows grow downwards)";
    EXPECT_NEAR(finRow(1.0 / 12.0, -0.1, 0.1, false), finRow(3.0 / 12.0, -0.1, 0.1, false), 1.0)
        << "the dorsal fin moved up or down";
    std::printf("pectoral fin: %.1f rows lower at the bottom of its beat\n", down - up);
}

// The widest column of the species presets (the giant green anemone's foot, 17 cm across) at
// 1280 x 720, filling a quarter of the frame's width: along scanlines across it, the shading has no
// kink where two facets meet. A facet edge is a jump in the slope of the luminance; the test
// takes the largest change of slope inside the column (three pixels in from its outline) against
// the median change there: 1.4 with the column's 32-vertex rings, 26 with 8 (the facet edges).
// ANEMONE_DUMP_FACETS=FILE.png writes the picture.
TEST(Render, TheWidestColumnShowsNoFacetEdges) {
    const model::AnemoneSpecies* species = model::findAnemoneSpecies("anthopleura-xanthogrammica");
    ASSERT_NE(species, nullptr);
    WorldDesc desc;
    const model::AnemoneFibers anemone = model::addAnemone(desc, *species, {});
    World world(desc);
    const double radius = world.fiberDesc(anemone.foot).radii.front();
    render::Camera camera;
    camera.position = {0, -0.55, 0.06};
    camera.target = {0, 0, 0.035};
    camera.fovDegrees = 40;
    constexpr int kWide = 1280, kHigh = 720;
    render::DrawOptions options;
    options.fogDensity = 0.0f;
    options.shadows = false;
    options.detail = false;  // the verrucae are colour, not shading
    const render::Image image = drawWith(world, camera, options, 1, kWide, kHigh);
    if (const char* dump = std::getenv("ANEMONE_DUMP_FACETS")) {
        std::string e;
        render::writePng(image, dump, e);
    }
    const auto luminance = [&](int x, int y) {
        const std::size_t i = 4 * (std::size_t(y) * image.width + std::size_t(x));
        return 0.2126 * image.rgba[i] + 0.7152 * image.rgba[i + 1] + 0.0722 * image.rgba[i + 2];
    };
    // The column is olive (green above blue), the water blue-green (blue above green).
    const auto isColumn = [&](int x, int y) {
        const std::size_t i = 4 * (std::size_t(y) * image.width + std::size_t(x));
        return image.rgba[i + 1] > image.rgba[i + 2];
    };
    double worst = 0.0;
    for (const double height : {0.2, 0.4, 0.6, 0.8}) {
        const double z = height * species->footHeight;
        double xc = 0, yd = 0;
        ASSERT_TRUE(render::projectToImage(camera, kWide, kHigh, {0, -radius, z}, xc, yd));
        const int y = int(yd);
        int from = int(xc), to = int(xc);
        while (from > 0 && isColumn(from - 1, y)) --from;
        while (to + 1 < kWide && isColumn(to + 1, y)) ++to;
        ASSERT_GT(to - from, kWide / 5) << "the column should span a fifth of the frame";
        // Three pixels in from the outline, whose anti-aliasing is not shading.
        std::vector<double> slope;
        for (int x = from + 3; x < to - 3; ++x)
            slope.push_back(luminance(x + 1, y) - luminance(x, y));
        std::vector<double> bend;
        for (std::size_t i = 3; i + 3 < slope.size(); ++i) {
            // Over 3 pixels on each side, so that the 8-bit rounding of single pixels is not seen.
            double before = 0, after = 0;
            for (std::size_t k = 1; k <= 3; ++k) before += slope[i - k], after += slope[i + k - 1];
            bend.push_back(std::abs(after - before) / 3.0);
        }
        std::vector<double> sorted = bend;
        std::sort(sorted.begin(), sorted.end());
        const double typical = sorted[sorted.size() / 2] + 0.25;
        worst = std::max(worst, sorted.back() / typical);
    }
    EXPECT_LT(worst, 6.0) << "a kink in the column's shading: a facet edge";
    RecordProperty("worstBend", std::to_string(worst));
}

// A. fragacea's column, close up, with its species' green spots and without: the spots cover a
// part of the red column (green above red there), and each animal (seed) has its own layout.
// ANEMONE_DUMP_SPOTS=FILE.png writes the spotted picture.
TEST(Render, TheStrawberryAnemoneHasGreenSpotsOnItsRedColumn) {
    const model::AnemoneSpecies* species = model::findAnemoneSpecies("actinia-fragacea");
    ASSERT_NE(species, nullptr);
    ASSERT_EQ(species->columnPattern, FiberLook::Pattern::Spots);
    constexpr int kWide = 640, kHigh = 360;
    // Per pixel: 1 where green is above red (a spot), 0 on the red column, -1 elsewhere (the
    // water is blue above both).
    const auto draw = [&](bool spots, std::uint64_t seed) {
        WorldDesc desc;
        model::AnemonePlacement placement;
        placement.seed = seed;
        const model::AnemoneFibers anemone = model::addAnemone(desc, *species, placement);
        if (!spots) desc.fibers[anemone.foot].look.pattern = FiberLook::Pattern::None;
        World world(desc);
        render::Camera camera;
        camera.position = {0, -0.2, 0.03};
        camera.target = {0, 0, 0.025};
        camera.fovDegrees = 40;
        render::DrawOptions options;
        options.fogDensity = 0.0f;
        options.shadows = false;
        const render::Image image = drawWith(world, camera, options, 1, kWide, kHigh);
        if (const char* dump = std::getenv("ANEMONE_DUMP_SPOTS"); dump && spots && seed == 1) {
            std::string e;
            render::writePng(image, dump, e);
        }
        std::vector<int> mask(std::size_t(kWide) * kHigh, -1);
        for (std::size_t p = 0; p < mask.size(); ++p) {
            const std::uint8_t* c = image.rgba.data() + 4 * p;
            if (c[0] > c[2] + 10) mask[p] = 0;
            if (c[1] > c[0] + 10 && c[1] > c[2]) mask[p] = 1;
        }
        return mask;
    };
    const auto spotShare = [](const std::vector<int>& mask) {
        double column = 0, spots = 0;
        for (const int m : mask) column += m >= 0, spots += m == 1;
        return spots / std::max(column, 1.0);
    };
    const std::vector<int> spotted = draw(true, 1), plain = draw(false, 1), other = draw(true, 2);
    EXPECT_GT(spotShare(spotted), 0.04);
    EXPECT_LT(spotShare(spotted), 0.4);
    EXPECT_LT(spotShare(plain), 0.002) << "green without the pattern";
    std::size_t differ = 0, spotPixels = 0;
    for (std::size_t p = 0; p < spotted.size(); ++p) {
        spotPixels += spotted[p] == 1;
        differ += (spotted[p] == 1) != (other[p] == 1);
    }
    EXPECT_GT(differ, spotPixels / 2) << "two animals with the same spots";
    RecordProperty("spotShare", std::to_string(spotShare(spotted)));
    std::printf(
        "spots: %.3f of the column (%.4f without); %zu spot pixels, %zu differ between "
        "two seeds\n",
        spotShare(spotted), spotShare(plain), spotPixels, differ);
}

// The flat sand of scenes/species.toml seen from above, in front of the anemones, with the
// ground's detail and without: ripples make the sand's luminance vary over twice as much (11
// against 3.5, the caustics), and stones and shells make spots far from the sand's median.
// ANEMONE_DUMP_SAND=FILE.png writes it.
TEST(Render, TheSandHasRipplesAndStones) {
    const Scene scene = loadScene("species.toml");
    World world(scene.world);
    render::Camera camera;
    camera.position = {0, -0.62, 0.22};
    camera.target = {0, -0.36, 0.0};
    camera.fovDegrees = 40;
    render::DrawOptions options;
    options.fogDensity = 0.0f;
    options.shadows = false;
    const render::Image plain = [&] {
        render::DrawOptions o = options;
        o.detail = false;
        return drawWith(world, camera, o);
    }();
    const render::Image detailed = drawWith(world, camera, options);
    if (const char* dump = std::getenv("ANEMONE_DUMP_SAND")) {
        std::string e;
        render::writePng(detailed, dump, e);
    }
    // Over the picture's middle half, all of it sand.
    const auto statistics = [](const render::Image& image, double& spread, double& outliers) {
        std::vector<double> l;
        for (int y = image.height / 4; y < 3 * image.height / 4; ++y) {
            for (int x = image.width / 4; x < 3 * image.width / 4; ++x) {
                const std::uint8_t* c = image.rgba.data() + 4 * (std::size_t(y) * image.width + x);
                l.push_back(0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
            }
        }
        double mean = 0, square = 0;
        for (const double v : l) mean += v / double(l.size());
        for (const double v : l) square += (v - mean) * (v - mean) / double(l.size());
        spread = std::sqrt(square);
        std::vector<double> sorted = l;
        std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
        const double median = sorted[sorted.size() / 2];
        outliers = 0;
        for (const double v : l) outliers += std::abs(v - median) > 40.0;
        outliers /= double(l.size());
    };
    double plainSpread = 0, plainOutliers = 0, spread = 0, outliers = 0;
    statistics(plain, plainSpread, plainOutliers);
    statistics(detailed, spread, outliers);
    EXPECT_GT(spread, 2.0 * plainSpread + 1.0) << "no ripples";
    EXPECT_GT(outliers, 0.001) << "no stones or shells";
    EXPECT_LT(outliers, 0.2);
    EXPECT_LT(plainOutliers, 0.001);
    std::printf(
        "sand: luminance spread %.2f (%.2f without the detail), %.4f of pixels far from "
        "the median (%.4f)\n",
        spread, plainSpread, outliers, plainOutliers);
}

// Looking up at the sun through empty water, with light shafts and without: the shafts only add
// light, at least 6 grey levels somewhere, in separate bands that fan out from the sun (several
// bright runs along a row across the picture), not as one glow. ANEMONE_DUMP_SHAFTS=FILE.png.
TEST(Render, LightShaftsFanOutFromTheSun) {
    World world{WorldDesc{}};
    render::Camera camera;
    camera.position = {0, 0, 0};
    camera.target = glm::normalize(Vec3(0.25, 0.35, 1.0));
    camera.fovDegrees = 70;
    render::DrawOptions options;
    options.shadows = false;
    const render::Image with = drawWith(world, camera, options);
    options.detail = false;
    const render::Image without = drawWith(world, camera, options);
    if (const char* dump = std::getenv("ANEMONE_DUMP_SHAFTS")) {
        std::string e;
        render::writePng(with, dump, e);
    }
    const auto luminance = [](const render::Image& image, int x, int y) {
        const std::uint8_t* c = image.rgba.data() + 4 * (std::size_t(y) * image.width + x);
        return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    };
    double lowest = 1e9, highest = -1e9;
    for (int y = 0; y < with.height; ++y) {
        for (int x = 0; x < with.width; ++x) {
            const double added = luminance(with, x, y) - luminance(without, x, y);
            lowest = std::min(lowest, added);
            highest = std::max(highest, added);
        }
    }
    EXPECT_GE(lowest, -1.0) << "shafts take light away";
    EXPECT_GE(highest, 6.0) << "no shafts";
    // A row a quarter down from the top: count the runs brighter than half the brightest.
    const int y = with.height / 4;
    int runs = 0;
    bool inside = false;
    for (int x = 0; x < with.width; ++x) {
        const bool bright = luminance(with, x, y) - luminance(without, x, y) > 0.5 * highest;
        runs += bright && !inside;
        inside = bright;
    }
    EXPECT_GE(runs, 3) << "one glow, not shafts";
    std::printf("shafts: up to %.1f grey levels added, %d bright bands along one row\n", highest,
                runs);
}

// The giant green anemone's oral disc from above, its tentacles taken away: the mouth at the
// disc's centre is far darker than the disc around it, with the detail, and is not there without.
// ANEMONE_DUMP_DISC=FILE.png writes the picture.
TEST(Render, TheOralDiscHasAMouthAtItsCentre) {
    const model::AnemoneSpecies* species = model::findAnemoneSpecies("anthopleura-xanthogrammica");
    ASSERT_NE(species, nullptr);
    WorldDesc desc;
    const model::AnemoneFibers anemone = model::addAnemone(desc, *species, {});
    desc.fibers.resize(anemone.foot + 1);  // the tentacles come after the foot that carries them
    World world(desc);
    const Vec3 top = world.fiberDesc(anemone.foot).restNodes.back();
    render::Camera camera;
    camera.position = top + Vec3(0, -0.001, 0.3);
    camera.target = top;
    camera.fovDegrees = 40;
    render::DrawOptions options;
    options.fogDensity = 0.0f;
    options.shadows = false;
    const render::Image image = drawWith(world, camera, options);
    options.detail = false;
    const render::Image plain = drawWith(world, camera, options);
    if (const char* dump = std::getenv("ANEMONE_DUMP_DISC")) {
        std::string e;
        render::writePng(image, dump, e);
    }
    const auto luminanceAt = [&](const render::Image& im, Vec3 p) {
        double x = 0, y = 0;
        EXPECT_TRUE(render::projectToImage(camera, im.width, im.height, p, x, y));
        const std::uint8_t* c = im.rgba.data() + 4 * (std::size_t(y) * im.width + std::size_t(x));
        return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    };
    // Halfway out from the mouth to the rim, on the slit's short side.
    const Vec3 disc = top + Vec3(0, 0.5 * species->footRadius, 0);
    const double mouth = luminanceAt(image, top), around = luminanceAt(image, disc);
    EXPECT_LT(mouth, 0.5 * around) << "no mouth";
    EXPECT_GT(luminanceAt(plain, top), 0.7 * luminanceAt(plain, disc)) << "a mouth without detail";
    std::printf("oral disc: mouth %.0f, disc %.0f (without the detail: %.0f, %.0f)\n", mouth,
                around, luminanceAt(plain, top), luminanceAt(plain, disc));
}

TEST(Render, PngIsWrittenInFullOrNotAtAll) {
    render::Image image;
    image.width = 4;
    image.height = 2;
    image.rgba.assign(32, 200);
    std::string error;
    const auto folder = std::filesystem::temp_directory_path() / "anemone-render-test";
    std::filesystem::create_directories(folder);
    EXPECT_TRUE(render::writePng(image, folder / "ok.png", error)) << error;
    EXPECT_GT(std::filesystem::file_size(folder / "ok.png"), 8u);
    EXPECT_FALSE(render::writePng(image, folder / "missing" / "x.png", error));
    EXPECT_FALSE(error.empty());
    EXPECT_FALSE(std::filesystem::exists(folder / "missing"));
}

}  // namespace
}  // namespace anemone
