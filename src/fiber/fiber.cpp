// Fiber descriptions: radius profiles, straight skeletons, validation.
#include <anemone/fiber.hpp>

#include <glm/geometric.hpp>

#include <cmath>
#include <string>

namespace anemone {

std::vector<double> geometricRadii(int nodeCount, double base, double ratio) {
    std::vector<double> radii(static_cast<std::size_t>(std::max(nodeCount, 0)));
    double r = base;
    for (double& value : radii) {
        value = r;
        r *= ratio;
    }
    return radii;
}

std::vector<double> linearRadii(int nodeCount, double base, double tip) {
    std::vector<double> radii(static_cast<std::size_t>(std::max(nodeCount, 0)));
    for (std::size_t i = 0; i < radii.size(); ++i) {
        const double u = radii.size() > 1 ? double(i) / double(radii.size() - 1) : 0.0;
        radii[i] = base + (tip - base) * u;
    }
    return radii;
}

std::vector<Vec3> straightNodes(Vec3 root, Vec3 direction, int nodeCount, double segmentLength) {
    const Vec3 d = glm::normalize(direction);
    std::vector<Vec3> nodes(static_cast<std::size_t>(std::max(nodeCount, 0)));
    for (std::size_t i = 0; i < nodes.size(); ++i)
        nodes[i] = root + d * (segmentLength * double(i));
    return nodes;
}

std::string validate(const FiberDesc& fiber) {
    const std::size_t n = fiber.restNodes.size();
    if (n < 2) return "a fiber needs at least 2 nodes, got " + std::to_string(n);
    if (n > kMaxNodesPerFiber) {
        return "a fiber has at most " + std::to_string(kMaxNodesPerFiber) + " nodes, got " +
               std::to_string(n);
    }
    if (fiber.radii.size() != n) {
        return "a fiber needs one radius per node: " + std::to_string(n) + " nodes but " +
               std::to_string(fiber.radii.size()) + " radii";
    }
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 p = fiber.restNodes[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            return "node " + std::to_string(i) + " has a non-finite coordinate";
        }
        if (!(fiber.radii[i] > 0.0) || !std::isfinite(fiber.radii[i])) {
            return "radius " + std::to_string(i) + " must be finite and > 0 (m)";
        }
        if (i > 0) {
            const double length = glm::length(p - fiber.restNodes[i - 1]);
            if (!(length > 0.0) || !std::isfinite(length)) {
                return "segment " + std::to_string(i) + " (nodes " + std::to_string(i - 1) +
                       " and " + std::to_string(i) + ") has " +
                       (std::isfinite(length) ? "zero length"
                                              : "a length past the largest number") +
                       "; consecutive nodes must differ and be less than 1e308 m apart";
            }
        }
    }
    if (!(fiber.stiffness > 0.0) || !std::isfinite(fiber.stiffness)) {
        return "stiffness K must be finite and > 0";
    }
    if (!(fiber.exponent >= 0.0) || !(fiber.exponent <= kMaxExponent)) {
        return "exponent n must be >= 0 and <= 64";
    }
    if (!(fiber.density >= 0.0) || !std::isfinite(fiber.density)) {
        return "density must be finite and >= 0 (0 = the fluid's)";
    }
    if (!(fiber.youngModulus > 0.0) || !std::isfinite(fiber.youngModulus)) {
        return "Young's modulus must be finite and > 0 (Pa)";
    }
    if (!(fiber.thickness >= 0.0) || !std::isfinite(fiber.thickness)) {
        return "thickness must be finite and >= 0 (m, 0 = a round section)";
    }
    if (!(fiber.breakingForce > 0.0)) return "breaking force must be > 0 (infinity = never)";
    return {};
}

}  // namespace anemone
