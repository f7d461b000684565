// The species patterns in C++: the shader's code (pattern_code.inl) compiled with glm's types and
// functions, which have GLSL's names.
#include <anemone/skin.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace anemone::skin {
namespace {
namespace shared {
using glm::abs;
using glm::dot;
using glm::floor;
using glm::fract;
using glm::length;
using glm::mix;
using glm::mod;
using glm::smoothstep;
using glm::vec2;
using glm::vec3;
#define ANEMONE_PATTERN_CODE(...) __VA_ARGS__
#include "pattern_code.inl"
#undef ANEMONE_PATTERN_CODE
}  // namespace shared
}  // namespace

float patternCellsAlong(const FiberDesc& fiber) {
    double length = 0.0, radius = 0.0;
    for (std::size_t i = 1; i < fiber.restNodes.size(); ++i)
        length += glm::length(fiber.restNodes[i] - fiber.restNodes[i - 1]);
    for (const double r : fiber.radii) radius += r / double(fiber.radii.size());
    const double around = std::max(fiber.look.patternCells, 1);
    return float(std::max(
        1.0, std::round(around * length / (2.0 * std::numbers::pi * std::max(radius, 1e-9)))));
}

float patternCover(const FiberLook& look, float along, glm::vec2 uv, float pixel) {
    // The shader measures u from atan(sin, cos), half a turn from the skin's u.
    const glm::vec2 shaderUv(uv.x + 0.5f - std::floor(uv.x + 0.5f), uv.y);
    return shared::patternCoverOnSkin(int(look.pattern), shaderUv,
                                      float(std::max(look.patternCells, 1)), along, look.variation,
                                      pixel);
}

}  // namespace anemone::skin
