// The seabed's part of the field kernel (docs/flow.md), as lane loops like the rest of
// sampleLanes, so that a block's nodes go through it together: the smooth floor under each point,
// the wall layer at the floor and the rocks, and the boundary layer. The rocks' surfaces are met
// by few points, and their noise by none of the lane loops: those lanes go one by one.
#pragma once

#include <anemone/obstacles.hpp>

#include <cmath>

#include "../core/vectorize.hpp"
#include "snapshot.hpp"

namespace anemone::detail {

/// A rock's outward unit normal at the unit direction u from its centre, distance r (seabed.cpp).
[[nodiscard]] Vec3 rockNormalAt(const Rock& rock, Vec3 u, double r);

/// 1 at and inside a surface, 0 from `thickness` out, a smoothstep between: the share of the
/// normal flow the wall layer takes away at distance `gap`.
template <class Real>
inline Real wallWeight(Real gap, Real thickness) {
    Real t = gap / thickness;
    t = t > Real(0) ? t : Real(0);  // inside, or NaN: all of it
    t = t < Real(1) ? t : Real(1);
    return Real(1) - t * t * (Real(3) - Real(2) * t);
}

/// Catmull-Rom weights of the four samples around fraction t of a cell, and their derivatives in t.
template <class Real>
inline void catmullRom(Real t, Real* __restrict weight, Real* __restrict slope) {
    const Real t2 = t * t, t3 = t2 * t;
    weight[0] = Real(0.5) * (-t3 + Real(2) * t2 - t);
    weight[1] = Real(0.5) * (Real(3) * t3 - Real(5) * t2 + Real(2));
    weight[2] = Real(0.5) * (Real(-3) * t3 + Real(4) * t2 + t);
    weight[3] = Real(0.5) * (t3 - t2);
    slope[0] = Real(0.5) * (Real(-3) * t2 + Real(4) * t - Real(1));
    slope[1] = Real(0.5) * (Real(9) * t2 - Real(10) * t);
    slope[2] = Real(0.5) * (Real(-9) * t2 + Real(8) * t + Real(1));
    slope[3] = Real(0.5) * (Real(3) * t2 - Real(2) * t);
}

/// The floor as the water sees it (FloorPoint, seabed.hpp) at `kLanes` points: the terrain's
/// samples joined by Catmull-Rom splines, a C1 surface; the edge samples continue beyond the
/// edges, where the floor is flat along that axis.
template <int kLanes, class Real>
inline void floorLanes(const Terrain& t, const Real* __restrict px, const Real* __restrict py,
                       Real* __restrict height, Real* __restrict slopeX, Real* __restrict slopeY) {
    if (t.countX < 2 || t.countY < 2) {  // a single sample (or none): flat
        const Real flat = t.heights.empty() ? Real(0) : static_cast<Real>(t.heights[0]);
        for (int l = 0; l < kLanes; ++l) height[l] = flat, slopeX[l] = slopeY[l] = Real(0);
        return;
    }
    const Real originX = static_cast<Real>(t.origin.x), originY = static_cast<Real>(t.origin.y);
    const Real perCell = static_cast<Real>(1.0 / t.cellSize);
    const Real lastX = static_cast<Real>(t.countX - 1), lastY = static_cast<Real>(t.countY - 1);
    const int countX = t.countX, countY = t.countY;
    const double* const samples = t.heights.data();
    ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
        Real fx = (px[l] - originX) * perCell, fy = (py[l] - originY) * perCell;
        const Real insideX = (fx >= Real(0) && fx <= lastX) ? Real(1) : Real(0);
        const Real insideY = (fy >= Real(0) && fy <= lastY) ? Real(1) : Real(0);
        fx = fx > Real(0) ? fx : Real(0);  // NaN: the first sample
        fy = fy > Real(0) ? fy : Real(0);
        fx = fx < lastX ? fx : lastX;
        fy = fy < lastY ? fy : lastY;
        int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
        ix = ix < countX - 2 ? ix : countX - 2;
        iy = iy < countY - 2 ? iy : countY - 2;
        const Real u = fx - static_cast<Real>(ix), v = fy - static_cast<Real>(iy);
        Real wx[4], dx[4], wy[4], dy[4];
        catmullRom(u, wx, dx);
        catmullRom(v, wy, dy);
        const int columns[4] = {ix > 0 ? ix - 1 : 0, ix, ix + 1,
                                ix + 2 < countX ? ix + 2 : countX - 1};
        const int rows[4] = {iy > 0 ? iy - 1 : 0, iy, iy + 1,
                             iy + 2 < countY ? iy + 2 : countY - 1};
        Real h = Real(0), sx = Real(0), sy = Real(0);
        for (int b = 0; b < 4; ++b) {
            const double* const row = samples + static_cast<std::ptrdiff_t>(rows[b]) * countX;
            Real along = Real(0), alongSlope = Real(0);
            for (int a = 0; a < 4; ++a) {
                const Real sample = static_cast<Real>(row[columns[a]]);
                along += wx[a] * sample;
                alongSlope += dx[a] * sample;
            }
            h += wy[b] * along;
            sx += wy[b] * alongSlope;
            sy += dy[b] * along;
        }
        height[l] = h;
        slopeX[l] = sx * perCell * insideX;
        slopeY[l] = sy * perCell * insideY;
    }
}

/// The canopy's shelter (Canopy, anemone/field.hpp) at `kLanes` points `height` above the floor:
/// the column centres' h and s interpolated bilinearly (the edge columns continue beyond the
/// edges), and the flow below h multiplied by exp(-s (1 - z / h)).
template <int kLanes, class Real>
inline void applyCanopyLanes(const Canopy& canopy, const Real* __restrict px,
                             const Real* __restrict py, const Real* __restrict height,
                             Real* __restrict vx, Real* __restrict vy, Real* __restrict vz) {
    const Real originX = static_cast<Real>(canopy.origin.x),
               originY = static_cast<Real>(canopy.origin.y);
    const Real perCell = static_cast<Real>(1.0 / canopy.columnSize);
    const Real lastX = static_cast<Real>(canopy.countX - 1),
               lastY = static_cast<Real>(canopy.countY - 1);
    const int countX = canopy.countX, countY = canopy.countY;
    Real top[kLanes], shelter[kLanes];
    ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
        Real fx = (px[l] - originX) * perCell - Real(0.5),
             fy = (py[l] - originY) * perCell - Real(0.5);
        fx = fx > Real(0) ? fx : Real(0);  // NaN: the first column
        fy = fy > Real(0) ? fy : Real(0);
        fx = fx < lastX ? fx : lastX;
        fy = fy < lastY ? fy : lastY;
        const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
        const int nextX = ix + 1 < countX ? ix + 1 : ix, nextY = iy + 1 < countY ? iy + 1 : iy;
        const Real u = fx - static_cast<Real>(ix), v = fy - static_cast<Real>(iy);
        const std::size_t c00 = static_cast<std::size_t>(iy) * countX + ix,
                          c10 = static_cast<std::size_t>(iy) * countX + nextX,
                          c01 = static_cast<std::size_t>(nextY) * countX + ix,
                          c11 = static_cast<std::size_t>(nextY) * countX + nextX;
        const auto bilinear = [&](const std::vector<double>& at) {
            const Real low = static_cast<Real>(at[c00]) + u * static_cast<Real>(at[c10] - at[c00]);
            const Real high = static_cast<Real>(at[c01]) + u * static_cast<Real>(at[c11] - at[c01]);
            return low + v * (high - low);
        };
        top[l] = bilinear(canopy.height);
        shelter[l] = bilinear(canopy.shelter);
    }
    for (int l = 0; l < kLanes; ++l) {  // libm's exp, lane by lane, inside canopies only
        const Real h = top[l];
        if (!(height[l] < h)) continue;
        const Real z = height[l] > Real(0) ? height[l] : Real(0);
        const Real f = std::exp(-shelter[l] * (Real(1) - z / h));
        vx[l] *= f;
        vy[l] *= f;
        vz[l] *= f;
    }
}

/// What sampleLanes ends with when a seabed shapes the flow, after the singularities, their
/// images and the rocks' doublets are summed into v: the wall layer at the floor and at the
/// rocks, then the boundary layer's factor and the canopy's shelter.
template <int kLanes, class Real>
inline void applySeabedLanes(const SeabedSnapshot& seabed, const Real* __restrict px,
                             const Real* __restrict py, const Real* __restrict pz,
                             Real* __restrict vx, Real* __restrict vy, Real* __restrict vz) {
    const Obstacles& obstacles = *seabed.obstacles;
    const SeabedSettings& settings = seabed.settings;
    const bool solid = settings.flow == SeabedFlow::Solid;
    const Real wall = static_cast<Real>(settings.wallLayer);
    Real height[kLanes] = {};  // above the floor (read only with a terrain)
    if (obstacles.terrain) {
        Real slopeX[kLanes], slopeY[kLanes];
        floorLanes<kLanes>(*obstacles.terrain, px, py, height, slopeX, slopeY);
        ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) height[l] =
            pz[l] - height[l];
        // The wall layer's thickness is measured vertically, as the boundary layer's height.
        if (solid) {
            ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
                const Real toUnit =
                    Real(1) / std::sqrt(Real(1) + slopeX[l] * slopeX[l] + slopeY[l] * slopeY[l]);
                const Real nx = -slopeX[l] * toUnit, ny = -slopeY[l] * toUnit, nz = toUnit;
                const Real share =
                    wallWeight(height[l], wall) * (vx[l] * nx + vy[l] * ny + vz[l] * nz);
                vx[l] -= share * nx;
                vy[l] -= share * ny;
                vz[l] -= share * nz;
            }
        }
    }
    if (solid) {
        for (const Rock& rock : obstacles.rocks) {
            const Real cx = static_cast<Real>(rock.center.x), cy = static_cast<Real>(rock.center.y),
                       cz = static_cast<Real>(rock.center.z);
            const double reach =
                rock.radius * (1.0 + std::abs(rock.roughness)) + settings.wallLayer;
            const Real reach2 = static_cast<Real>(reach * reach);
            int near = 0;  // a count, not a flag: an integer sum reduction vectorises
            ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
                const Real dx = px[l] - cx, dy = py[l] - cy, dz = pz[l] - cz;
                near += dx * dx + dy * dy + dz * dz < reach2 ? 1 : 0;
            }
            if (near == 0) continue;
            // The few lanes near the rock, one by one: the radial gap first (one noise
            // evaluation), the normal only within the layer.
            for (int l = 0; l < kLanes; ++l) {
                const Vec3 d = Vec3{px[l], py[l], pz[l]} - rock.center;
                const double r = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
                if (!(r > 0.0) || !(r < reach)) continue;  // (its centre: no direction)
                const Vec3 u = d / r;
                const double share = wallWeight(r - rock.surfaceRadius(u), settings.wallLayer);
                if (!(share > 0.0)) continue;
                const Vec3 n = rockNormalAt(rock, u, r);
                const double along = share * (vx[l] * n.x + vy[l] * n.y + vz[l] * n.z);
                vx[l] = static_cast<Real>(vx[l] - along * n.x);
                vy[l] = static_cast<Real>(vy[l] - along * n.y);
                vz[l] = static_cast<Real>(vz[l] - along * n.z);
            }
        }
    }
    if (obstacles.terrain && settings.boundaryLayer == BoundaryLayer::Log) {
        const LogLayer& layer = seabed.logLayer;
        const Real top = static_cast<Real>(layer.layerHeight), half = Real(0.5) * top;
        const Real perRoughness = static_cast<Real>(1.0 / layer.roughness);
        const Real perLogAtTheTop = static_cast<Real>(layer.inverseLogAtTheTop);
        Real factor[kLanes];
        for (int l = 0; l < kLanes; ++l) {  // libm's log1p, lane by lane, where it is needed
            const Real h = height[l];
            factor[l] = (h > Real(0) && h < top) ? std::log1p(h * perRoughness) : Real(0);
        }
        ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
            const Real h = height[l];
            const Real log = factor[l] * perLogAtTheTop;
            Real t = (h - half) / half;
            t = t > Real(0) ? t : Real(0);
            t = t < Real(1) ? t : Real(1);
            Real f = log + t * t * (Real(3) - Real(2) * t) * (Real(1) - log);
            f = h > Real(0) ? f : Real(0);
            f = h < top ? f : Real(1);
            vx[l] *= f;
            vy[l] *= f;
            vz[l] *= f;
        }
    }
    if (obstacles.terrain && seabed.canopy && !seabed.canopy->empty())
        applyCanopyLanes<kLanes>(*seabed.canopy, px, py, height, vx, vy, vz);
}

}  // namespace anemone::detail
