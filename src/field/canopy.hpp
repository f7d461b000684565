// The canopy the water feels (docs/flow.md#canopies): the fibers on a terrain summed, segment by
// segment, into square columns of frontal area, from which each column's canopy height and
// shelter follow (Canopy, anemone/field.hpp). Both builders use it: the World, from its fibers'
// shapes every step, and seabedOf, from their rest shapes.
#pragma once

#include <anemone/field.hpp>
#include <anemone/obstacles.hpp>
#include <anemone/settings.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace anemone::detail {

/// The columns over a terrain that `settings` asks for, as a double (a hostile cell size gives
/// more than any integer holds): what the cost model and the loader check before building.
[[nodiscard]] double canopyColumnCount(const Terrain& terrain, const CanopySettings& settings);

/// Sums fiber segments into the columns of a canopy.
class CanopyColumns {
public:
    /// Empty columns over `terrain` (countX x countY of `settings.columnSize`, from its origin, so
    /// that they cover it). Keeps the capacity of earlier ones.
    void reset(const Terrain& terrain, const CanopySettings& settings);

    /// One segment: its midpoint's (x, y) and height above the floor (m), its vertical extent
    /// |dz| and its diameter (m). What it shows the horizontal current is d |dz|, shared
    /// bilinearly among the four columns whose centres surround the midpoint, so that the canopy
    /// changes smoothly as a fiber sways from column to column (a segment outside the terrain is
    /// not counted).
    void add(double x, double y, double heightAboveFloor, double verticalExtent, double diameter) {
        const double cx = (x - originX_) * perColumn_, cy = (y - originY_) * perColumn_;
        if (!(cx >= 0.0 && cx < double(countX_) && cy >= 0.0 && cy < double(countY_))) return;
        const double fx = cx - 0.5, fy = cy - 0.5;  // from column (0, 0)'s centre
        const double floorX = std::floor(fx), floorY = std::floor(fy);
        const double u = fx - floorX, v = fy - floorY;
        const int x0 = std::max(0, static_cast<int>(floorX)),
                  y0 = std::max(0, static_cast<int>(floorY));
        const int x1 = std::min(countX_ - 1, static_cast<int>(floorX) + 1),
                  y1 = std::min(countY_ - 1, static_cast<int>(floorY) + 1);
        const double area = diameter * verticalExtent;
        const double moment = area * std::max(0.0, heightAboveFloor);
        const auto share = [&](int ix, int iy, double weight) {
            const std::size_t c = static_cast<std::size_t>(iy) * static_cast<std::size_t>(countX_) +
                                  static_cast<std::size_t>(ix);
            frontalArea_[c] += weight * area;
            areaHeight_[c] += weight * moment;
        };
        share(x0, y0, (1.0 - u) * (1.0 - v));
        share(x1, y0, u * (1.0 - v));
        share(x0, y1, (1.0 - u) * v);
        share(x1, y1, u * v);
    }

    /// The canopy from the segments added: per column h = 2 sum(d |dz| z) / sum(d |dz|) (a stand
    /// of upright stems of height h has its frontal area's centroid at h / 2) and
    /// s = Canopy::kShelterPerFrontalDrag C_D sum(d |dz|) / columnSize^2.
    void finish(Canopy& out) const;

private:
    double originX_ = 0, originY_ = 0, columnSize_ = 1, perColumn_ = 1, dragCoefficient_ = 1;
    int countX_ = 0, countY_ = 0;
    std::vector<double> frontalArea_, areaHeight_;
};

}  // namespace anemone::detail
