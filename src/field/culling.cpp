#include "culling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace anemone::detail {
namespace {

// The largest reach indexed, m: a singularity whose reach is larger (huge Phi, tiny cut-off)
// reaches every block in any scene this library can hold, and is checked in every query.
constexpr double kUnbounded = 1e15;

std::vector<double> reaches(const std::vector<double>& phi, double cullSpeed) {
    std::vector<double> reach2(phi.size());
    for (std::size_t j = 0; j < phi.size(); ++j) {
        reach2[j] = std::min(std::abs(phi[j]) / cullSpeed, kUnbounded * kUnbounded);
    }
    return reach2;
}

double boxDistance2(double x, double y, double z, Vec3 lo, Vec3 hi) {
    const double dx = std::max({lo.x - x, 0.0, x - hi.x});
    const double dy = std::max({lo.y - y, 0.0, y - hi.y});
    const double dz = std::max({lo.z - z, 0.0, z - hi.z});
    return dx * dx + dy * dy + dz * dz;
}

}  // namespace

void CullIndex::Grid::build(const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& reach2) {
    const std::size_t n = x.size();
    maxReach = 0.0;
    double loX = std::numeric_limits<double>::infinity(), hiX = -loX, loY = loX, hiY = -loX;
    for (std::size_t j = 0; j < n; ++j) {
        maxReach = std::max(maxReach, std::sqrt(reach2[j]));
        loX = std::min(loX, x[j]);
        hiX = std::max(hiX, x[j]);
        loY = std::min(loY, y[j]);
        hiY = std::max(hiY, y[j]);
    }
    // Cells as large as the largest reach (a query then looks at few cells), at most 256 a side.
    constexpr int kMaxCells = 256;
    originX = n ? loX : 0.0;
    originY = n ? loY : 0.0;
    const double extent = n ? std::max(hiX - loX, hiY - loY) : 0.0;
    cell = std::max({maxReach, extent / kMaxCells, 1e-9});
    countX = n ? int(std::min<double>(kMaxCells, (hiX - loX) / cell + 1.0)) : 1;
    countY = n ? int(std::min<double>(kMaxCells, (hiY - loY) / cell + 1.0)) : 1;
    const auto cellOf = [&](std::size_t j) {
        const int cx = int(std::clamp((x[j] - originX) / cell, 0.0, double(countX - 1)));
        const int cy = int(std::clamp((y[j] - originY) / cell, 0.0, double(countY - 1)));
        return std::size_t(cy) * std::size_t(countX) + std::size_t(cx);
    };
    start.assign(std::size_t(countX) * std::size_t(countY) + 1, 0);
    for (std::size_t j = 0; j < n; ++j) ++start[cellOf(j) + 1];
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    items.resize(n);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t j = 0; j < n; ++j) items[fill[cellOf(j)]++] = std::uint32_t(j);
}

void CullIndex::build(const FieldSnapshot& snapshot, double cullSpeed) {
    radialReach2_ = reaches(snapshot.radialPhi, cullSpeed);
    whirlReach2_ = reaches(snapshot.whirlPhi, cullSpeed);
    radial_.build(snapshot.radialX, snapshot.radialY, radialReach2_);
    whirl_.build(snapshot.whirlX, snapshot.whirlY, whirlReach2_);
}

void CullIndex::select(const FieldSnapshot& s, Vec3 lo, Vec3 hi, FieldSnapshot& out) const {
    out.time = s.time;
    out.directional.assign(s.directional.begin(), s.directional.end());
    out.waves.assign(s.waves.begin(), s.waves.end());
    for (auto* v :
         {&out.radialX, &out.radialY, &out.radialZ, &out.radialPhi, &out.radialCore,
          &out.radialReach2, &out.whirlX, &out.whirlY, &out.whirlZ, &out.whirlAxisX,
          &out.whirlAxisY, &out.whirlAxisZ, &out.whirlPhi, &out.whirlCore, &out.whirlReach2}) {
        v->clear();
    }
    // Every singularity in the cells the box, grown by the largest reach, overlaps; then the
    // exact test of its own reach against the box.
    const auto visit = [&](const Grid& g, const std::vector<double>& x,
                           const std::vector<double>& y, const std::vector<double>& z,
                           const std::vector<double>& reach2, auto&& take) {
        if (x.empty()) return;
        const auto cellIndex = [&](double v, double origin, int count) {
            // Clamped as a double: far-away boxes must not overflow an int.
            return int(std::clamp(std::floor((v - origin) / g.cell), 0.0, double(count - 1)));
        };
        const int x0 = cellIndex(lo.x - g.maxReach, g.originX, g.countX),
                  x1 = cellIndex(hi.x + g.maxReach, g.originX, g.countX),
                  y0 = cellIndex(lo.y - g.maxReach, g.originY, g.countY),
                  y1 = cellIndex(hi.y + g.maxReach, g.originY, g.countY);
        for (int cy = y0; cy <= y1; ++cy) {
            for (int cx = x0; cx <= x1; ++cx) {
                const std::size_t c = std::size_t(cy) * std::size_t(g.countX) + std::size_t(cx);
                for (std::uint32_t k = g.start[c]; k < g.start[c + 1]; ++k) {
                    const std::uint32_t j = g.items[k];
                    if (boxDistance2(x[j], y[j], z[j], lo, hi) < reach2[j]) take(j);
                }
            }
        }
    };
    visit(radial_, s.radialX, s.radialY, s.radialZ, radialReach2_, [&](std::uint32_t j) {
        out.radialX.push_back(s.radialX[j]);
        out.radialY.push_back(s.radialY[j]);
        out.radialZ.push_back(s.radialZ[j]);
        out.radialPhi.push_back(s.radialPhi[j]);
        out.radialCore.push_back(s.radialCore[j]);
        out.radialReach2.push_back(radialReach2_[j]);
    });
    visit(whirl_, s.whirlX, s.whirlY, s.whirlZ, whirlReach2_, [&](std::uint32_t j) {
        out.whirlX.push_back(s.whirlX[j]);
        out.whirlY.push_back(s.whirlY[j]);
        out.whirlZ.push_back(s.whirlZ[j]);
        out.whirlAxisX.push_back(s.whirlAxisX[j]);
        out.whirlAxisY.push_back(s.whirlAxisY[j]);
        out.whirlAxisZ.push_back(s.whirlAxisZ[j]);
        out.whirlPhi.push_back(s.whirlPhi[j]);
        out.whirlCore.push_back(s.whirlCore[j]);
        out.whirlReach2.push_back(whirlReach2_[j]);
    });
}

}  // namespace anemone::detail
