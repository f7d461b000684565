// Scene builders shared by benchmarks, tests and examples.
#include <anemone/builders.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace anemone::builders {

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
    Singularity current;
    current.kind = SingularityKind::Directional;
    current.name = "current";
    current.axis = Track<Vec3>(Vec3{1, 0, 0});
    current.phi = Track<double>(0.15);
    current.waves.push_back(Wave{0.05, 2.0, 4.0, Vec3{1, 0, 0}, 0.0});
    desc.field.singularities.push_back(current);
    // Two fish swimming loops over the field, one carrying a Source, one a Hole.
    for (int fish = 0; fish < 2; ++fish) {
        Carrier c;
        c.name = fish == 0 ? "clownfish" : "tang";
        std::vector<Key<Vec3>> keys;
        const double period = fish == 0 ? 8.0 : 11.0, r = fish == 0 ? 0.5 : 0.7;
        for (int k = 0; k <= 8; ++k) {
            const double a = 2.0 * std::numbers::pi * k / 8.0 * (fish == 0 ? 1.0 : -1.0);
            keys.push_back({period * k / 8.0, Vec3{r * std::cos(a), r * std::sin(a), 0.15}});
        }
        c.path = Track<Vec3>(keys, Interpolation::Smooth, Extrapolation::Loop);
        desc.field.carriers.push_back(c);
        Singularity s;
        s.kind = fish == 0 ? SingularityKind::Source : SingularityKind::Hole;
        s.name = c.name + (fish == 0 ? "-source" : "-hole");
        s.carrier = fish;
        s.phi = Track<double>(0.002);
        s.phiMax = Track<double>(0.5);
        desc.field.singularities.push_back(s);
    }
    return desc;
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
    Singularity current;
    current.kind = SingularityKind::Directional;
    current.name = "current";
    current.axis = Track<Vec3>(Vec3{1, 0.3, 0});
    current.phi = Track<double>(0.08);
    current.waves.push_back(Wave{0.04, 1.5, 5.0, Vec3{1, 0, 0}, 0.0});
    desc.field.singularities.push_back(current);
    // Fish on circles of their own, centres and radii spread over the meadow by a fixed LCG.
    std::uint64_t state = params.seed * 6364136223846793005ull + 1442695040888963407ull;
    const auto uniform = [&state] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * 0x1.0p-53;
    };
    for (int i = 0; i < params.fish; ++i) {
        Carrier c;
        c.name = "fish-" + std::to_string(i);
        const Vec3 centre{(2 * uniform() - 1) * half, (2 * uniform() - 1) * half, 0.25};
        const double radius = 0.3 + uniform() * std::max(0.3, half * 0.3);
        const double period = 6.0 + 8.0 * uniform(), phase = 2.0 * std::numbers::pi * uniform();
        const double turn = i % 2 == 0 ? 1.0 : -1.0;
        std::vector<Key<Vec3>> keys;
        for (int k = 0; k <= 8; ++k) {
            const double a = phase + turn * 2.0 * std::numbers::pi * k / 8.0;
            keys.push_back(
                {period * k / 8.0, centre + Vec3{radius * std::cos(a), radius * std::sin(a), 0.0}});
        }
        c.path = Track<Vec3>(keys, Interpolation::Smooth, Extrapolation::Loop);
        c.look.length = 0.12;
        desc.field.carriers.push_back(c);
        Singularity s;
        s.kind = i % 2 == 0 ? SingularityKind::Hole : SingularityKind::Source;
        s.name = c.name + (i % 2 == 0 ? "-hole" : "-source");
        s.carrier = i;
        s.phi = Track<double>(0.001);
        s.phiMax = Track<double>(0.3);
        desc.field.singularities.push_back(s);
    }
    return desc;
}

}  // namespace anemone::builders
