// Small worlds the solver tests share.
#pragma once

#include <anemone/anemone.hpp>

#include <glm/geometric.hpp>

namespace anemone::test {

/// The paper's figure-12 fiber (docs/paper-map.md#figure-12-fiber): 22 nodes spaced 5, radius 4
/// shrinking 6 % per node.
inline FiberDesc figure12Fiber(Vec3 root = {0, 0, 0}, double stiffness = 1e5,
                               double exponent = 2.0) {
    FiberDesc f;
    f.restNodes = straightNodes(root, {0, 0, 1}, 22, 5.0);
    f.radii = geometricRadii(22, 4.0, 0.94);
    f.stiffness = stiffness;
    f.exponent = exponent;
    return f;
}

inline Singularity local(SingularityKind kind, Vec3 center, double phi, double phiMax) {
    Singularity s;
    s.kind = kind;
    s.center = center;
    s.phi = phi;
    s.phiMax = phiMax;
    return s;
}

inline Singularity current(Vec3 direction, double speed) {
    Singularity s;
    s.kind = SingularityKind::Directional;
    s.axis = direction;
    s.phi = speed;
    return s;
}

inline WorldDesc paperDensity() {
    WorldDesc desc;
    desc.settings.fluid.density = 1000.0;
    return desc;
}

/// Every node position of every fiber, in fiber order.
inline std::vector<Vec3> allPositions(const World& world) {
    std::vector<Vec3> out;
    for (FiberId f = 0; f < world.fiberCount(); ++f) {
        for (int i = 0; i < world.nodeCount(f); ++i) out.push_back(world.nodePosition(f, i));
    }
    return out;
}

}  // namespace anemone::test
