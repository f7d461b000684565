#include "canopy.hpp"

#include <cmath>

namespace anemone::detail {
namespace {

/// Columns along one axis of `samples` terrain samples: enough to cover them, at least one.
double columnsAlong(const Terrain& terrain, int samples, double columnSize) {
    const double extent = std::max(0, samples - 1) * terrain.cellSize;
    return std::max(1.0, std::ceil(extent / columnSize));
}

}  // namespace

double canopyColumnCount(const Terrain& terrain, const CanopySettings& settings) {
    return columnsAlong(terrain, terrain.countX, settings.columnSize) *
           columnsAlong(terrain, terrain.countY, settings.columnSize);
}

void CanopyColumns::reset(const Terrain& terrain, const CanopySettings& settings) {
    const auto along = [&](int samples) {
        return static_cast<int>(columnsAlong(terrain, samples, settings.columnSize));
    };
    originX_ = terrain.origin.x;
    originY_ = terrain.origin.y;
    columnSize_ = settings.columnSize;
    perColumn_ = 1.0 / settings.columnSize;
    dragCoefficient_ = settings.dragCoefficient;
    countX_ = along(terrain.countX);
    countY_ = along(terrain.countY);
    const std::size_t columns =
        static_cast<std::size_t>(countX_) * static_cast<std::size_t>(countY_);
    frontalArea_.assign(columns, 0.0);
    areaHeight_.assign(columns, 0.0);
}

void CanopyColumns::finish(Canopy& out) const {
    out.origin = {originX_, originY_};
    out.columnSize = columnSize_;
    out.countX = countX_;
    out.countY = countY_;
    out.height.resize(frontalArea_.size());
    out.shelter.resize(frontalArea_.size());
    const double shelterPerArea =
        Canopy::kShelterPerFrontalDrag * dragCoefficient_ / (columnSize_ * columnSize_);
    for (std::size_t c = 0; c < frontalArea_.size(); ++c) {
        const double area = frontalArea_[c];
        const bool stands = area > 0.0;
        out.height[c] = stands ? 2.0 * areaHeight_[c] / area : 0.0;
        out.shelter[c] = stands ? shelterPerArea * area : 0.0;
    }
}

}  // namespace anemone::detail
