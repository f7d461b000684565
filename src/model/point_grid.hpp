// A hash grid of points in the plane: the generators' neighbour queries (is any placed anemone
// closer than the spacing? which three guides are nearest?) in time that does not grow with the
// number of points placed, so a table of 10^5 items costs about 10^5 queries, not 10^10.
#pragma once

#include <anemone/world.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

namespace anemone::detail {

class PointGrid {
public:
    explicit PointGrid(double cellSize) : cell_(cellSize > 0.0 ? cellSize : 1.0) {}

    void insert(int index, double x, double y) {
        const std::int64_t i = cellOf(x), j = cellOf(y);
        cells_[key(i, j)].push_back({index, i, j, x, y});
        ++size_;
    }
    [[nodiscard]] std::size_t size() const { return size_; }

    /// Whether a point lies strictly closer than `radius` to (x, y) (radius at most a cell).
    [[nodiscard]] bool anyCloserThan(double x, double y, double radius) const {
        const std::int64_t cx = cellOf(x), cy = cellOf(y);
        for (std::int64_t i = cx - 1; i <= cx + 1; ++i) {
            for (std::int64_t j = cy - 1; j <= cy + 1; ++j) {
                const auto it = cells_.find(key(i, j));
                if (it == cells_.end()) continue;
                for (const Point& p : it->second) {
                    if (p.i == i && p.j == j && distance(x - p.x, y - p.y) < radius) return true;
                }
            }
        }
        return false;
    }

    /// The `k` points nearest (x, y), nearest first, ties broken by index; searched in rings of
    /// cells outwards until no unvisited cell can hold a nearer point.
    [[nodiscard]] std::vector<int> nearest(double x, double y, std::size_t k) const {
        struct Found {
            double distance;
            int index;
        };
        std::vector<Found> found;
        k = std::min(k, size_);
        const std::int64_t cx = cellOf(x), cy = cellOf(y);
        for (std::int64_t ring = 0;; ++ring) {
            for (std::int64_t i = cx - ring; i <= cx + ring; ++i) {
                for (std::int64_t j = cy - ring; j <= cy + ring; ++j) {
                    if (std::max(std::abs(i - cx), std::abs(j - cy)) != ring) continue;
                    const auto it = cells_.find(key(i, j));
                    if (it == cells_.end()) continue;
                    for (const Point& p : it->second) {
                        if (p.i == i && p.j == j)
                            found.push_back({distance(x - p.x, y - p.y), p.index});
                    }
                }
            }
            std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
                return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
            });
            if (found.size() > k) found.resize(k);
            // Every cell beyond this ring is at least `ring` cells from the query's cell.
            if (found.size() == k && (k == 0 || found.back().distance <= double(ring) * cell_))
                break;
        }
        std::vector<int> indices;
        for (const Found& f : found) indices.push_back(f.index);
        return indices;
    }

private:
    struct Point {
        int index;
        std::int64_t i, j;  ///< its cell: two cells may share a hash key
        double x, y;
    };
    /// As glm::length of (dx, dy, 0), to the bit, so a query decides as the all-pairs loop did.
    static double distance(double dx, double dy) { return std::sqrt(dx * dx + dy * dy + 0.0); }
    [[nodiscard]] std::int64_t cellOf(double v) const {
        const double c = std::floor(v / cell_);
        constexpr double kLimit = 1e15;  // far beyond any scene; keeps the cast defined
        return static_cast<std::int64_t>(std::clamp(c, -kLimit, kLimit));
    }
    static std::uint64_t key(std::int64_t i, std::int64_t j) {
        return static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
               static_cast<std::uint64_t>(j);
    }
    double cell_;
    std::unordered_map<std::uint64_t, std::vector<Point>> cells_;
    std::size_t size_ = 0;
};

}  // namespace anemone::detail
