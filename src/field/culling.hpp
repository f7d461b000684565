// Culling (docs/paper-map.md#culling): each local singularity reaches as far as its nominal speed
// |Phi| / d^2 stays above the cut-off speed; beyond that its contribution is windowed to zero
// (smoothly, see cullWindow), so a block of fibers need only see the singularities whose reach
// touches its bounds. A uniform grid over the singularities' centres finds those in a few cell
// lookups, so the cost per block does not grow with the number of fish.
#pragma once

#include <anemone/field.hpp>

#include "snapshot.hpp"

#include <cstdint>
#include <vector>

namespace anemone::detail {

class CullIndex {
public:
    /// Indexes the local singularities of `snapshot` for a cut-off speed > 0 (m/s).
    void build(const SnapshotData& snapshot, double cullSpeed);
    /// Fills `out` with the singularities of the indexed snapshot whose reach meets the box
    /// [lo, hi], each with its reach (so sampling `out` gives the windowed field), and every
    /// Directional field. Keeps `out`'s capacity: no allocation once warmed up.
    void select(const SnapshotData& snapshot, Vec3 lo, Vec3 hi, SnapshotData& out) const;

private:
    struct Grid {
        double originX = 0, originY = 0, cell = 1;
        int countX = 1, countY = 1;
        std::vector<std::uint32_t> start, items;  // CSR: items of cell c are [start[c], start[c+1])
        double maxReach = 0;
        void build(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& reach2);
    };
    std::vector<double> radialReach2_, whirlReach2_;
    Grid radial_, whirl_;
};

}  // namespace anemone::detail
