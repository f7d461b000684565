// An anemone (paper section 3.1): the foot as one wide fiber, the tentacles on its oral disc by
// spiral phyllotaxis, each tentacle anchored on the foot's top node (docs/paper-map.md#anchoring).
#include <anemone/model.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

#include "point_grid.hpp"
#include "random.hpp"

namespace anemone::model {
namespace {

// An animal's look variation in [0, 1) from its seed: a hash (SplitMix64's finaliser), not a draw
// from the seed's random sequence, which would move every tentacle the sequence places.
float lookVariation(std::uint64_t seed) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return float(z >> 40) / float(1u << 24);
}

}  // namespace

AnemoneFibers addAnemone(WorldDesc& world, const AnemoneSpecies& species,
                         const AnemonePlacement& placement) {
    const double s = placement.scale;
    detail::Random random(placement.seed);
    AnemoneFibers out;

    // The foot: a column from the ground to the oral disc, a little wider at its base.
    FiberDesc foot;
    foot.restNodes = straightNodes(placement.position, {0, 0, 1}, species.footNodes,
                                   species.footHeight * s / (species.footNodes - 1));
    foot.radii =
        linearRadii(species.footNodes, species.footRadius * s * 1.1, species.footRadius * s);
    foot.stiffness = species.footStiffness;
    foot.exponent = species.footExponent;
    foot.youngModulus = species.footYoungModulus;
    foot.look.skin = FiberLook::Skin::Column;
    foot.look.baseColour = species.columnColour;
    foot.look.tipColour = species.columnColour;
    foot.look.stripeColour = species.columnSpotColour;
    foot.look.discColour = species.discColour;
    foot.look.pattern = species.columnPattern;
    foot.look.patternCells = species.columnPatternCells;
    foot.look.patternColour = species.columnSpotColour;
    foot.look.variation = lookVariation(placement.seed);
    // The mouth: a slit within the bare centre of the disc that the tentacles leave.
    foot.look.mouth = float(0.8 * species.mouthRadius / species.footRadius);
    foot.look.group = species.name + " foot";
    out.foot = static_cast<FiberId>(world.fibers.size());
    world.fibers.push_back(std::move(foot));
    const Vec3 top = world.fibers.back().restNodes.back();

    // The tentacle bases.
    PhyllotaxisParams disc;
    disc.mouthRadius = species.mouthRadius * s;
    disc.discRadius = species.footRadius * s;
    disc.baseRadiusAtMouth = species.tentacleBaseRadiusAtMouth * s;
    disc.baseRadiusAtRim = species.tentacleBaseRadiusAtRim * s;
    disc.count = placement.tentacleCount >= 0 ? placement.tentacleCount : species.tentacleCount;
    out.layout = placement.arrangement.value_or(species.arrangement) == TentacleArrangement::Cycles
                     ? tentacleCycles(disc)
                     : spiralPhyllotaxis(disc);

    const double yaw = placement.yaw + random.uniform(0.0, 2.0 * 3.141592653589793);
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    out.firstTentacle = static_cast<FiberId>(world.fibers.size());
    out.tentacleCount = static_cast<int>(out.layout.centers.size());
    const int n = species.tentacleNodes;
    for (std::size_t k = 0; k < out.layout.centers.size(); ++k) {
        const Vec2 c = out.layout.centers[k];
        const Vec3 offset{cy * c.x - sy * c.y, sy * c.x + cy * c.y, 0.0};
        const double rho = glm::length(c);
        const double t = std::clamp(
            (rho - disc.mouthRadius) / std::max(disc.discRadius - disc.mouthRadius, 1e-12), 0.0,
            1.0);
        const double length = (species.tentacleLengthAtMouth +
                               (species.tentacleLengthAtRim - species.tentacleLengthAtMouth) * t) *
                              s * random.uniform(0.95, 1.05);
        const Vec3 outward = rho > 0.0 ? offset / rho : Vec3{1, 0, 0};
        FiberDesc tentacle;
        // A gentle outward curve: the direction turns from the base's tilt by `curl` to the tip.
        Vec3 p = top + offset;
        const double segment = length / (n - 1);
        for (int i = 0; i < n; ++i) {
            tentacle.restNodes.push_back(p);
            const double angle =
                species.outwardTilt * t + species.curl * (double(i) + 0.5) / (n - 1);
            p += segment * (std::cos(angle) * Vec3{0, 0, 1} + std::sin(angle) * outward);
        }
        const double base = out.layout.radii[k];
        tentacle.radii = linearRadii(n, base, base * species.tentacleTaper);
        tentacle.stiffness = species.tentacleStiffness;
        tentacle.exponent = species.tentacleExponent;
        tentacle.youngModulus = species.tentacleYoungModulus;
        tentacle.density = species.tentacleDensity;
        tentacle.anchorFiber = static_cast<int>(out.foot);
        tentacle.anchorNode = -1;
        tentacle.look.baseColour = species.tentacleBaseColour;
        tentacle.look.tipColour = species.tentacleTipColour;
        tentacle.look.stripes = species.tentacleStripes;
        tentacle.look.stripeColour = species.stripeColour;
        tentacle.look.tipTranslucency = species.tentacleTranslucency;
        tentacle.look.variation = lookVariation(placement.seed);
        tentacle.look.group = species.name + " tentacle";
        world.fibers.push_back(std::move(tentacle));
    }
    return out;
}

std::vector<Vec3> scatterOnGround(const ScatterParams& p) {
    detail::Random random(p.seed);
    std::vector<Vec3> points;
    detail::PointGrid placed(p.spacing);  // a try is tested against its neighbours only
    const int attempts = 200 * std::max(p.count, 1);
    for (int a = 0; a < attempts && static_cast<int>(points.size()) < p.count; ++a) {
        Vec3 q = p.center + Vec3{random.uniform(-0.5, 0.5) * p.sizeX,
                                 random.uniform(-0.5, 0.5) * p.sizeY, 0.0};
        bool ok = !(p.spacing > 0.0 && placed.anyCloserThan(q.x, q.y, p.spacing));
        if (!ok) continue;
        if (p.ground != nullptr) {
            if (p.ground->terrain) q.z += p.ground->terrain->heightAt(q.x, q.y);
            Vec3 outward;
            for (const Rock& rock : p.ground->rocks) {
                Obstacles one;
                one.rocks.push_back(rock);
                if (one.signedDistance(q, outward) < p.clearance) ok = false;
            }
        }
        if (ok) {
            placed.insert(static_cast<int>(points.size()), q.x, q.y);
            points.push_back(q);
        }
    }
    return points;
}

}  // namespace anemone::model
