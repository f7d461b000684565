// Scene builders shared by benchmarks, tests and examples.
#include <anemone/builders.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace anemone::builders {
namespace {

// A current along `direction` with one travelling wave.
Singularity waveCurrent(Vec3 direction, double speed, const Wave& wave) {
    Singularity current;
    current.kind = SingularityKind::Directional;
    current.name = "current";
    current.axis = Track<Vec3>(direction);
    current.phi = Track<double>(speed);
    current.waves.push_back(wave);
    return current;
}

// A fish circling `centre` on a smooth loop of 8 keys, a turn every `period` s starting at angle
// `phase` (counter-clockwise for turn = 1, clockwise for -1), carrying one local singularity.
struct CirclingFish {
    std::string name;
    Vec3 centre{0, 0, 0};
    double radius = 0.5, period = 8.0, phase = 0.0, turn = 1.0;
    SingularityKind kind = SingularityKind::Hole;
    double phi = 0.001, phiMax = 0.3;
    double length = -1.0;  ///< Carrier::Look::length (negative: automatic)
};
void addCirclingFish(WorldDesc& desc, const CirclingFish& fish) {
    Carrier c;
    c.name = fish.name;
    std::vector<Key<Vec3>> keys;
    for (int k = 0; k <= 8; ++k) {
        const double a = fish.phase + fish.turn * 2.0 * std::numbers::pi * k / 8.0;
        keys.push_back({fish.period * k / 8.0, fish.centre + Vec3{fish.radius * std::cos(a),
                                                                  fish.radius * std::sin(a), 0.0}});
    }
    c.path = Track<Vec3>(keys, Interpolation::Smooth, Extrapolation::Loop);
    c.look.length = fish.length;
    desc.field.carriers.push_back(c);
    Singularity s;
    s.kind = fish.kind;
    s.name = c.name + (fish.kind == SingularityKind::Source ? "-source" : "-hole");
    s.carrier = static_cast<int>(desc.field.carriers.size() - 1);
    s.phi = Track<double>(fish.phi);
    s.phiMax = Track<double>(fish.phiMax);
    desc.field.singularities.push_back(s);
}

}  // namespace

void addFiberGrid(WorldDesc& desc, const FiberGrid& grid) {
    for (int ix = 0; ix < grid.countX; ++ix) {
        for (int iy = 0; iy < grid.countY; ++iy) {
            const Vec3 root =
                grid.center + Vec3{(ix - 0.5 * (grid.countX - 1)) * grid.spacingX,
                                   (iy - 0.5 * (grid.countY - 1)) * grid.spacingY, 0.0};
            FiberDesc f;
            f.restNodes = straightNodes(root, Vec3{0, 0, 1}, grid.nodeCount, grid.segmentLength);
            f.radii = grid.radii;
            f.stiffness = grid.stiffness;
            f.exponent = grid.exponent;
            f.density = grid.density;
            f.youngModulus = grid.youngModulus;
            f.thickness = grid.thickness;
            f.breakingForce = grid.breakingForce;
            desc.fibers.push_back(std::move(f));
        }
    }
}

WorldDesc paperBenchmark() {
    WorldDesc desc;
    desc.settings.fluid.density = 1000.0;
    // 36 clusters of 41 fibers (the paper's 36 anemones of a foot and 40 tentacles), each fiber 10
    // nodes: 14,760 nodes. Clusters on a 6 x 6 grid 0.25 m apart; fibers on a sunflower disc.
    const int clusters = 6, fibersPerCluster = 41, nodes = 10;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int cx = 0; cx < clusters; ++cx) {
        for (int cy = 0; cy < clusters; ++cy) {
            const Vec3 center{(cx - 2.5) * 0.25, (cy - 2.5) * 0.25, 0.0};
            for (int k = 0; k < fibersPerCluster; ++k) {
                const double radius = 0.04 * std::sqrt((k + 0.5) / fibersPerCluster);
                const double angle = k * golden;
                const Vec3 root =
                    center + Vec3{radius * std::cos(angle), radius * std::sin(angle), 0.0};
                FiberDesc f;
                f.restNodes = straightNodes(root, Vec3{0, 0, 1}, nodes, 0.01);
                f.radii = linearRadii(nodes, 0.003, 0.0015);
                f.stiffness = 1.5e6;
                f.exponent = 2.0;
                desc.fibers.push_back(std::move(f));
            }
        }
    }
    // A gentle current along x with a travelling wave.
    desc.field.singularities.push_back(
        waveCurrent(Vec3{1, 0, 0}, 0.15, Wave{0.05, 2.0, 4.0, Vec3{1, 0, 0}, 0.0}));
    // Two fish swimming loops over the field, one carrying a Source, one a Hole.
    addCirclingFish(desc, {"clownfish", Vec3{0, 0, 0.15}, 0.5, 8.0, 0.0, 1.0,
                           SingularityKind::Source, 0.002, 0.5});
    addCirclingFish(
        desc, {"tang", Vec3{0, 0, 0.15}, 0.7, 11.0, 0.0, -1.0, SingularityKind::Hole, 0.002, 0.5});
    return desc;
}

std::string validate(const MeadowBenchmark& params) {
    const auto outside = [](const char* what, long long value, CountRange range) {
        return std::string(what) + " = " + std::to_string(value) + ": expected " +
               std::to_string(range.min) + " to " + std::to_string(range.max);
    };
    if (!MeadowBenchmark::kBladesRange.contains(params.blades))
        return outside("blades", params.blades, MeadowBenchmark::kBladesRange);
    if (!MeadowBenchmark::kNodeCountRange.contains(params.nodeCount))
        return outside("nodes", params.nodeCount, MeadowBenchmark::kNodeCountRange);
    if (!MeadowBenchmark::kFishRange.contains(params.fish))
        return outside("fish", params.fish, MeadowBenchmark::kFishRange);
    return {};
}

WorldDesc meadowBenchmark(const MeadowBenchmark& params) {
    WorldDesc desc;
    desc.settings.fluid.density = 1025.0;
    const int side = std::max(1, int(std::ceil(std::sqrt(double(params.blades)))));
    constexpr double kSpacing = 0.03, kHeight = 0.2;
    const int nodes = std::max(2, params.nodeCount);
    const double half = 0.5 * (side - 1) * kSpacing;
    desc.fibers.reserve(std::size_t(params.blades));
    for (int k = 0; k < params.blades; ++k) {
        const Vec3 root{(k % side) * kSpacing - half, (k / side) * kSpacing - half, 0.0};
        FiberDesc f;
        f.restNodes = straightNodes(root, Vec3{0, 0, 1}, nodes, kHeight / (nodes - 1));
        f.radii = linearRadii(nodes, 0.002, 0.001);
        f.stiffness = 3e5;
        f.exponent = 2.0;
        f.look.skin = FiberLook::Skin::Ribbon;
        f.look.baseColour = {0.10f, 0.30f, 0.12f};
        f.look.tipColour = {0.35f, 0.55f, 0.20f};
        f.look.group = "meadow blade";
        desc.fibers.push_back(std::move(f));
    }
    desc.field.singularities.push_back(
        waveCurrent(Vec3{1, 0.3, 0}, 0.08, Wave{0.04, 1.5, 5.0, Vec3{1, 0, 0}, 0.0}));
    // Fish on circles of their own, centres and radii spread over the meadow by a fixed LCG.
    std::uint64_t state = params.seed * 6364136223846793005ull + 1442695040888963407ull;
    const auto uniform = [&state] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * 0x1.0p-53;
    };
    for (int i = 0; i < params.fish; ++i) {
        CirclingFish fish;
        fish.name = "fish-" + std::to_string(i);
        fish.centre = Vec3{(2 * uniform() - 1) * half, (2 * uniform() - 1) * half, 0.25};
        fish.radius = 0.3 + uniform() * std::max(0.3, half * 0.3);
        fish.period = 6.0 + 8.0 * uniform();
        fish.phase = 2.0 * std::numbers::pi * uniform();
        fish.turn = i % 2 == 0 ? 1.0 : -1.0;
        fish.kind = i % 2 == 0 ? SingularityKind::Hole : SingularityKind::Source;
        fish.length = 0.12;
        addCirclingFish(desc, fish);
    }
    return desc;
}

}  // namespace anemone::builders
