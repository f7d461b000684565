// Plants of guide fibers and interpolated fibers (the paper's section 5.4 and figure 18): a few
// stems are simulated; many more follow the blend of their three nearest guides.
#include <anemone/model.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "point_grid.hpp"
#include "random.hpp"

namespace anemone::model {
namespace {

// A stem from `root` leaning outward from the plant's centre by `lean` (rad).
FiberDesc stem(const GuidedPlantParams& p, Vec3 root, double lean) {
    const Vec3 outward = glm::length(Vec3{root.x - p.center.x, root.y - p.center.y, 0}) > 0
                             ? glm::normalize(Vec3{root.x - p.center.x, root.y - p.center.y, 0})
                             : Vec3{1, 0, 0};
    FiberDesc f;
    f.restNodes = straightNodes(root, std::cos(lean) * Vec3{0, 0, 1} + std::sin(lean) * outward,
                                p.nodeCount, p.segmentLength);
    f.radii.assign(static_cast<std::size_t>(p.nodeCount), p.fiberRadius);
    f.stiffness = p.stiffness;
    f.exponent = p.exponent;
    f.youngModulus = p.youngModulus;
    f.density = p.density;
    f.look.baseColour = p.baseColour;
    f.look.tipColour = p.tipColour;
    f.look.group = "guided plant";
    return f;
}

// A point of the disc, uniform by area.
Vec3 rootOnDisc(const GuidedPlantParams& p, detail::Random& random, double& lean) {
    const double r = p.radius * std::sqrt(random.unit()),
                 a = 2.0 * std::numbers::pi * random.unit();
    lean = p.lean * (r / std::max(p.radius, 1e-12)) * random.uniform(0.7, 1.0);
    return p.center + Vec3{r * std::cos(a), r * std::sin(a), 0.0};
}

}  // namespace

GuidedPlantFibers addGuidedPlant(WorldDesc& world, const GuidedPlantParams& p) {
    detail::Random random(p.seed);
    GuidedPlantFibers out;
    out.firstGuide = static_cast<FiberId>(world.fibers.size());
    std::vector<Vec3> guideRoots;
    for (int g = 0; g < p.guides; ++g) {
        double lean = 0.0;
        const Vec3 root = rootOnDisc(p, random, lean);
        guideRoots.push_back(root);
        world.fibers.push_back(stem(p, root, lean));
    }
    out.guides = p.guides;
    // About one guide per cell of the disc's square, so a nearest-guide query visits a few.
    detail::PointGrid guideGrid(2.0 * p.radius / std::sqrt(std::max(p.guides, 1)));
    for (std::size_t g = 0; g < guideRoots.size(); ++g)
        guideGrid.insert(static_cast<int>(g), guideRoots[g].x, guideRoots[g].y);
    out.firstInterpolated = static_cast<FiberId>(world.fibers.size());
    for (int k = 0; k < p.interpolated && p.guides > 0; ++k) {
        double lean = 0.0;
        const Vec3 root = rootOnDisc(p, random, lean);
        // The three nearest guides, weighted by inverse distance.
        const std::vector<int> nearest = guideGrid.nearest(root.x, root.y, 3);
        const std::size_t n = nearest.size();
        FiberDesc f = stem(p, root, lean);
        for (std::size_t j = 0; j < n; ++j) {
            const double d = glm::length(guideRoots[static_cast<std::size_t>(nearest[j])] - root);
            f.guides.push_back(out.firstGuide + static_cast<FiberId>(nearest[j]));
            f.guideWeights.push_back(1.0 / std::max(d, 1e-6));
        }
        world.fibers.push_back(std::move(f));
        ++out.interpolated;
    }
    return out;
}

}  // namespace anemone::model
