// Seagrass meadows modelled on Zostera marina (eelgrass): shoots of a few long flat blades that
// float upright (air lacunae) and bend in the current.
#include <anemone/model.hpp>

#include <cmath>
#include <numbers>

#include "random.hpp"

namespace anemone::model {

std::array<double, 2> meadowShootCounts(const MeadowParams& meadow) {
    const double cell = 1.0 / std::sqrt(std::max(meadow.shootsPerSquareMetre, 1e-9));
    return {std::max(1.0, std::round(meadow.sizeX / cell)),
            std::max(1.0, std::round(meadow.sizeY / cell))};
}

std::size_t addSeagrassMeadow(WorldDesc& world, const SeagrassParams& grass,
                              const MeadowParams& meadow) {
    detail::Random random(meadow.seed);
    const std::array<double, 2> counts = meadowShootCounts(meadow);
    const int nx = static_cast<int>(counts[0]);
    const int ny = static_cast<int>(counts[1]);
    std::size_t blades = 0;
    for (int ix = 0; ix < nx; ++ix) {
        for (int iy = 0; iy < ny; ++iy) {
            // A jittered grid: one shoot per cell, anywhere in its middle 80 %.
            Vec3 shoot =
                meadow.center +
                Vec3{
                    (ix + 0.5 + random.uniform(-0.4, 0.4)) * meadow.sizeX / nx - 0.5 * meadow.sizeX,
                    (iy + 0.5 + random.uniform(-0.4, 0.4)) * meadow.sizeY / ny - 0.5 * meadow.sizeY,
                    0.0};
            const double phase = random.uniform(0.0, 2.0 * std::numbers::pi);
            if (meadow.ground != nullptr) {
                if (meadow.ground->terrain)
                    shoot.z += meadow.ground->terrain->heightAt(shoot.x, shoot.y);
                Vec3 outward;
                if (meadow.ground->signedDistance(shoot + Vec3{0, 0, 1e-3}, outward) < 0.0)
                    continue;  // in a rock
            }
            for (int b = 0; b < grass.bladesPerShoot; ++b) {
                const double azimuth = phase + 2.0 * std::numbers::pi * b / grass.bladesPerShoot;
                const double lean = grass.spread * random.uniform(0.3, 1.0);
                const Vec3 direction{std::sin(lean) * std::cos(azimuth),
                                     std::sin(lean) * std::sin(azimuth), std::cos(lean)};
                const double length =
                    grass.bladeLength * (1.0 + grass.bladeLengthJitter * random.uniform(-1.0, 1.0));
                FiberDesc blade;
                blade.restNodes = straightNodes(shoot, direction, grass.bladeNodes,
                                                length / (grass.bladeNodes - 1));
                blade.radii =
                    linearRadii(grass.bladeNodes, 0.5 * grass.bladeWidth, 0.35 * grass.bladeWidth);
                blade.stiffness = grass.stiffness;
                blade.exponent = grass.exponent;
                blade.youngModulus = grass.youngModulus;
                blade.thickness = grass.bladeThickness;
                blade.density = grass.density;
                blade.look.skin = FiberLook::Skin::Ribbon;
                blade.look.baseColour = grass.baseColour;
                blade.look.tipColour = grass.tipColour;
                blade.look.group = "seagrass blade";
                world.fibers.push_back(std::move(blade));
                ++blades;
            }
        }
    }
    return blades;
}

}  // namespace anemone::model
