// The water at the seabed (docs/flow.md): images in the floor, doublets round the rocks, and
// what the lane kernel (seabed_kernels.hpp) reads: the floor, the rocks' normals, the log layer.
#include "seabed.hpp"

#include <glm/geometric.hpp>

#include <cmath>

#include "field_kernels.hpp"
#include "seabed_kernels.hpp"

namespace anemone::detail {
namespace {

// The floor's image of every local singularity above it, in the floor's tangent plane below its
// centre: the mirrored field R V(R p) is a Source or Hole of the same Phi at the mirrored centre,
// and a Whirlwind of the same Phi at the mirrored centre with axis -R a (a reflection reverses
// the sense of a turn), so that on the plane the two normal components cancel exactly.
void addFloorImages(const Terrain& terrain, SnapshotData& out) {
    struct Mirror {
        bool valid = false;
        Vec3 center, normal;
    };
    const auto mirrorOf = [&](Vec3 c) {
        const FloorPoint floor = smoothFloorAt(terrain, c.x, c.y);
        Mirror m;
        if (!(c.z > floor.height)) return m;  // in the sand: no image
        m.normal = floor.normal();
        const double distance = (c.z - floor.height) * m.normal.z;
        m.center = c - 2.0 * distance * m.normal;
        m.valid = true;
        return m;
    };
    RadialSingularities& radial = out.radial;
    const std::size_t radialCount = radial.size();
    for (std::size_t j = 0; j < radialCount; ++j) {
        const Mirror m = mirrorOf({radial.x[j], radial.y[j], radial.z[j]});
        if (!m.valid) continue;
        radial.x.push_back(m.center.x);
        radial.y.push_back(m.center.y);
        radial.z.push_back(m.center.z);
        radial.phi.push_back(radial.phi[j]);
        radial.core.push_back(radial.core[j]);
    }
    WhirlSingularities& whirl = out.whirl;
    const std::size_t whirlCount = whirl.size();
    for (std::size_t j = 0; j < whirlCount; ++j) {
        const Mirror m = mirrorOf({whirl.x[j], whirl.y[j], whirl.z[j]});
        if (!m.valid) continue;
        const Vec3 axis{whirl.axisX[j], whirl.axisY[j], whirl.axisZ[j]};
        const Vec3 imageAxis = -(axis - 2.0 * glm::dot(axis, m.normal) * m.normal);
        whirl.x.push_back(m.center.x);
        whirl.y.push_back(m.center.y);
        whirl.z.push_back(m.center.z);
        whirl.axisX.push_back(imageAxis.x);
        whirl.axisY.push_back(imageAxis.y);
        whirl.axisZ.push_back(imageAxis.z);
        whirl.phi.push_back(whirl.phi[j]);
        whirl.core.push_back(whirl.core[j]);
    }
}

}  // namespace

Vec3 FloorPoint::normal() const {
    return glm::normalize(Vec3{-slopeX, -slopeY, 1.0});
}

FloorPoint smoothFloorAt(const Terrain& t, double x, double y) {
    FloorPoint floor;
    floorLanes<1>(t, &x, &y, &floor.height, &floor.slopeX, &floor.slopeY);
    return floor;
}

Vec3 rockNormalAt(const Rock& rock, Vec3 u, double r) {
    // The gradient of R over directions, by central differences (glm::perlin has no analytic
    // one). The step is small because the noise is only C2 across its lattice's faces, so
    // higher-order stencils do not help; at this step the normal holds to a few 1e-9
    // (truncation and the noise's own rounding balance there).
    constexpr double kStep = 3e-6;
    Vec3 gradient;
    for (int k = 0; k < 3; ++k) {
        Vec3 e{0, 0, 0};
        e[k] = kStep;
        gradient[k] = (rock.surfaceRadius(u + e) - rock.surfaceRadius(u - e)) / (2.0 * kStep);
    }
    // Only the gradient's part across u moves the surface: grad (|x| - R(x/|x|)) is
    // u - (I - u u^T) grad R / r.
    const Vec3 across = gradient - glm::dot(gradient, u) * u;
    return glm::normalize(u - across / r);
}

RockSurfacePoint rockSurfaceNear(const Rock& rock, Vec3 p) {
    RockSurfacePoint at;
    const Vec3 d = p - rock.center;
    const double r = glm::length(d);
    if (!(r > 0.0)) {
        at.gap = -rock.radius;
        return at;
    }
    const Vec3 u = d / r;
    at.gap = r - rock.surfaceRadius(u);
    at.normal = rockNormalAt(rock, u, r);
    return at;
}

LogLayer logLayer(double roughness, double layerHeight) {
    return {roughness, layerHeight, 1.0 / std::log1p(layerHeight / roughness)};
}

void prepareSeabed(const Seabed& seabed, SnapshotData& out) {
    if (!seabed.shapesTheFlow()) return;
    const Obstacles& obstacles = *seabed.obstacles;
    if (seabed.settings.flow == SeabedFlow::Solid) {
        if (obstacles.terrain) addFloorImages(*obstacles.terrain, out);
        // The flow at each rock's centre: the singularities' and their images', before any
        // doublet or wall (the seabed is still inactive here).
        RockDoublets& doublets = out.seabed.doublets;
        for (const Rock& rock : obstacles.rocks) {
            double ux = 0, uy = 0, uz = 0;
            sampleLanes<1>(out, &rock.center.x, &rock.center.y, &rock.center.z, &ux, &uy, &uz);
            doublets.x.push_back(rock.center.x);
            doublets.y.push_back(rock.center.y);
            doublets.z.push_back(rock.center.z);
            doublets.ux.push_back(ux);
            doublets.uy.push_back(uy);
            doublets.uz.push_back(uz);
            doublets.halfCube.push_back(0.5 * rock.radius * rock.radius * rock.radius);
            doublets.innerRadius2.push_back(0.25 * rock.radius * rock.radius);
        }
    }
    out.seabed.obstacles = seabed.obstacles;
    out.seabed.canopy = seabed.canopy;
    out.seabed.settings = seabed.settings;
    out.seabed.logLayer = logLayer(seabed.settings.roughness, seabed.settings.layerHeight);
}

}  // namespace anemone::detail

namespace anemone {

bool Seabed::shapesTheFlow() const {
    return obstacles && shapesTheFlow(*obstacles, settings, canopy && !canopy->empty());
}

bool Seabed::shapesTheFlow(const Obstacles& obstacles, const SeabedSettings& settings,
                           bool canopy) {
    if (obstacles.empty()) return false;
    const bool overTerrain = obstacles.terrain.has_value();
    return settings.flow == SeabedFlow::Solid ||
           (overTerrain && (canopy || settings.boundaryLayer == BoundaryLayer::Log));
}

}  // namespace anemone
