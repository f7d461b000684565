// Scene builders shared by benchmarks, tests and examples.
#include <anemone/builders.hpp>

#include <cmath>
#include <numbers>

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

}  // namespace anemone::builders
