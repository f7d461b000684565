// Collision-based spiral phyllotaxis: D. R. Fowler, P. Prusinkiewicz and J. Battjes, "A
// collision-based model of spiral phyllotaxis", SIGGRAPH 1992. Primordia (here tentacle bases)
// appear one after the other, each turned by the divergence angle from the last, at the first
// place along their ray where they touch no earlier one; the golden angle then gives the familiar
// interlocking spirals (the paper's figure 4). And the cycles most anemones carry their
// tentacles in, from the rim inwards.
#include <anemone/model.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace anemone::model {
namespace {

// Base radius at distance r from the centre: linear from the mouth to the rim.
double baseRadiusAt(const PhyllotaxisParams& p, double r) {
    const double span = std::max(p.discRadius - p.mouthRadius, 1e-12);
    const double t = std::clamp((r - p.mouthRadius) / span, 0.0, 1.0);
    return p.baseRadiusAtMouth + (p.baseRadiusAtRim - p.baseRadiusAtMouth) * t;
}

// Consecutive bases that did not fit before "fill the disc" stops.
constexpr int kMissesBeforeFull = 64;

}  // namespace

double DiscLayout::packingDensity(const PhyllotaxisParams& p) const {
    double area = 0.0;
    for (double r : radii) area += r * r;
    const double annulus = p.discRadius * p.discRadius - p.mouthRadius * p.mouthRadius;
    return annulus > 0.0 ? area / annulus : 0.0;
}

DiscLayout spiralPhyllotaxis(const PhyllotaxisParams& p) {
    DiscLayout layout;
    const std::size_t wanted = p.count > 0 ? static_cast<std::size_t>(p.count) : SIZE_MAX;
    int misses = 0;
    // The closest a base may come: r - b(r) = mouth, with b linear in r of slope g < 1.
    const double slope =
        (p.baseRadiusAtRim - p.baseRadiusAtMouth) / std::max(p.discRadius - p.mouthRadius, 1e-12);
    const double closest = p.mouthRadius + p.baseRadiusAtMouth / std::max(1.0 - slope, 1e-6);
    for (std::size_t k = 0; layout.centers.size() < wanted && misses < kMissesBeforeFull; ++k) {
        const double angle = static_cast<double>(k) * p.divergence;
        const Vec2 u{std::cos(angle), std::sin(angle)};
        // Walk out along the ray: whenever the base would overlap an earlier one, jump to where
        // it leaves that one (the larger root of |r u - c|^2 = (b + b_j)^2). r only grows, so
        // the walk ends.
        double r = closest;
        bool moved = true;
        for (int guard = 0; moved && guard < 10000; ++guard) {
            moved = false;
            const double b = baseRadiusAt(p, r);
            for (std::size_t j = 0; j < layout.centers.size(); ++j) {
                const Vec2 c = layout.centers[j];
                const double reach = b + layout.radii[j];
                const Vec2 d = r * u - c;
                if (d.x * d.x + d.y * d.y >= reach * reach * (1.0 - 1e-12)) continue;
                const double along = u.x * c.x + u.y * c.y;
                const double disc = along * along - (c.x * c.x + c.y * c.y) + reach * reach;
                r = std::max(r, along + std::sqrt(std::max(disc, 0.0))) + 1e-9 * reach;
                moved = true;
            }
        }
        const double b = baseRadiusAt(p, r);
        if (moved || r + b > p.discRadius) {
            ++misses;
            continue;
        }
        misses = 0;
        layout.centers.push_back(r * u);
        layout.radii.push_back(b);
    }
    return layout;
}

namespace {

// The ring radius r where a base touches the circle of radius `outside` from within:
// r + b(r) = outside, with b linear in r.
double ringInside(const PhyllotaxisParams& p, double outside) {
    const double slope =
        (p.baseRadiusAtRim - p.baseRadiusAtMouth) / std::max(p.discRadius - p.mouthRadius, 1e-12);
    return (outside - p.baseRadiusAtMouth + slope * p.mouthRadius) / (1.0 + slope);
}

// Room between the bases of cycles: centres kCycleGap times as far apart as touching bases'.
// Real discs are not packed tight: with it the presets carry about as many tentacles as the
// animals (docs/species.md).
constexpr double kCycleGap = 1.2;

}  // namespace

DiscLayout tentacleCycles(const PhyllotaxisParams& p) {
    DiscLayout layout;
    const std::size_t wanted = p.count > 0 ? static_cast<std::size_t>(p.count) : SIZE_MAX;
    double outside = p.discRadius;  // the circle the next ring's bases stay inside
    for (int cycle = 0; layout.centers.size() < wanted; ++cycle) {
        const double r = ringInside(p, outside);
        const double b = baseRadiusAt(p, r);
        if (r <= 0.0 || b <= 0.0 || r - b < p.mouthRadius) break;
        // As many as fit with neighbours' centres 2 b kCycleGap apart or more along the chord.
        if (kCycleGap * b >= r) break;
        const auto fits =
            static_cast<std::size_t>(std::floor(std::numbers::pi / std::asin(kCycleGap * b / r)));
        if (fits < 3) break;
        const std::size_t n = std::min(fits, wanted - layout.centers.size());
        const double step = 2.0 * std::numbers::pi / static_cast<double>(n);
        const double turn = 0.5 * step * static_cast<double>(cycle % 2);  // staggered rings
        for (std::size_t k = 0; k < n; ++k) {
            const double angle = turn + step * static_cast<double>(k);
            layout.centers.push_back(r * Vec2{std::cos(angle), std::sin(angle)});
            layout.radii.push_back(b);
        }
        outside = r - b - 2.0 * (kCycleGap - 1.0) * b;  // the next ring, kCycleGap as far
    }
    return layout;
}

}  // namespace anemone::model
