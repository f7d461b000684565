// The paper's fiber solver (Aliaga & Larboulette 2009, section 4), read as SPEC section 3 says:
//
//   for each node from the top down to the root (eq. 13):
//       F(N_i)   = A_i V(N_i) + F_L(N_{i+1}) + F_M(N_i)          net force
//       F_L, F_T = parts of F along / across the segment N_{i-1}N_i
//       tan a_i  = |F_T| / (k_i L_i),  k_i = r_i^n K              bending angle (eq. 10-11)
//       M(N_i)   = L_i (d_i x F_T),   |M| = |F_T| L_i             moment (SPEC 3.4)
//       F_M(N_{i-1}) = |M| / L_{i-1} * unit(N_{i-1}N_{i-2} x M)   transmitted to the next node (eq. 12)
//   then positions are rebuilt from the fixed root to the top (SPEC 3.2).
//
// The joint state is the direction of segment i in the frame of node i-1 (`local`). a_i is the
// total deflection from the rest direction (SPEC 3.1): the new direction is the rest direction
// turned by a_i towards F_T (SPEC 3.3), F_T taken into the same frame. The fixed-point update is
// relaxed (SPEC 3.13): local <- normalize((1 - w) local + w target). Positions are
// N_i = N_{i-1} + L_i G_{i-1} local_i, so every segment keeps its length exactly and the root never
// moves; G_i = G_{i-1} * minimalRotation(rest_i -> local_i) carries frames without twist.
#include <algorithm>
#include <cmath>

#include "../field/field_kernels.hpp"
#include "fiber_blocks.hpp"

namespace anemone::detail {
namespace {

constexpr int W = kLanes;

// v rotated by the unit quaternion (w, x, y, z): v + 2w (u x v) + 2 u x (u x v).
inline void rotate(double qw, double qx, double qy, double qz, double vx, double vy, double vz,
                   double& ox, double& oy, double& oz) {
    const double tx = 2.0 * (qy * vz - qz * vy);
    const double ty = 2.0 * (qz * vx - qx * vz);
    const double tz = 2.0 * (qx * vy - qy * vx);
    ox = vx + qw * tx + (qy * tz - qz * ty);
    oy = vy + qw * ty + (qz * tx - qx * tz);
    oz = vz + qw * tz + (qx * ty - qy * tx);
}

// Drag at a node (eq. 9 linear, or eq. 6-8 quadratic), N. The model is a template argument so
// that the lane loops have no branch.
template <DragModel kDrag>
inline void dragForce(const SolverConstants& c, double area, double radius, double vx, double vy,
                      double vz, double& fx, double& fy, double& fz) {
    if constexpr (kDrag == DragModel::Linear) {
        fx = area * vx;
        fy = area * vy;
        fz = area * vz;
    } else {
        // 1/2 rho |V|^2 L 2r C_D V/|V| = 2 A C_D |V| V, Re = rho |V| 2r / mu (eq. 8, corrected).
        const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
        const double reynolds = c.density * speed * 2.0 * radius / c.viscosity;
        const double dragCoefficient = reynolds < 5e5 ? 1.2 : 0.5;  // eq. 7
        const double scale = 2.0 * area * dragCoefficient * speed;
        fx = scale * vx;
        fy = scale * vy;
        fz = scale * vz;
    }
}

// tan a = ratio beyond which the joint is fully saturated: keeps cos/sin finite for any force.
constexpr double kMaxTangent = 1e100;

template <DragModel kDrag>
void stepBlock(const FiberBlock& block, const FiberModel& m, FiberState& s,
               const FieldSnapshot& field, const SolverConstants& c) {
    const std::size_t base = block.base;
    const int n = block.nodeCount;
    const std::size_t laneBase = block.laneBase;
    const double w = c.relaxation;

    // 1. The field at every node (eq. 1).
    for (int i = 0; i < n; ++i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        sampleLanes<W>(field, &s.posX[o], &s.posY[o], &s.posZ[o], &s.velocityX[o],
                       &s.velocityY[o], &s.velocityZ[o]);
    }

    // 2. Top-to-root force pass. carryL = F_L(N_{i+1}), carryM = F_M(N_i), per lane.
    double carryLX[W] = {}, carryLY[W] = {}, carryLZ[W] = {};
    double carryMX[W] = {}, carryMY[W] = {}, carryMZ[W] = {};
    for (int i = n - 1; i >= 1; --i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        const std::size_t op = o - W;  // node i-1
        // Direction of segment i-1 and its length; the root's virtual segment is its rest axis,
        // with L_1 stored at the root (SPEC 3.7).
        double parentX[W], parentY[W], parentZ[W];
        if (i == 1) {
            _Pragma("GCC ivdep") for (int l = 0; l < W; ++l) {
                parentX[l] = m.rootAxisX[laneBase + l];
                parentY[l] = m.rootAxisY[laneBase + l];
                parentZ[l] = m.rootAxisZ[laneBase + l];
            }
        } else {
            const std::size_t opp = op - W;  // node i-2
            _Pragma("GCC ivdep") for (int l = 0; l < W; ++l) {
                const double invParent = 1.0 / m.length[op + l];
                parentX[l] = (s.posX[op + l] - s.posX[opp + l]) * invParent;
                parentY[l] = (s.posY[op + l] - s.posY[opp + l]) * invParent;
                parentZ[l] = (s.posZ[op + l] - s.posZ[opp + l]) * invParent;
            }
        }
        _Pragma("GCC ivdep") for (int l = 0; l < W; ++l) {
            const double length = m.length[o + l];
            // Net force (eq. 13).
            double fx, fy, fz;
            dragForce<kDrag>(c, m.dragArea[o + l], m.radius[o + l], s.velocityX[o + l],
                      s.velocityY[o + l], s.velocityZ[o + l], fx, fy, fz);
            fx += s.externalX[o + l] + carryLX[l] + carryMX[l];
            fy += s.externalY[o + l] + carryLY[l] + carryMY[l];
            fz += s.externalZ[o + l] + carryLZ[l] + carryMZ[l];

            // Current segment direction d = N_{i-1}N_i / L_i.
            const double invLength = 1.0 / length;
            const double dx = (s.posX[o + l] - s.posX[op + l]) * invLength;
            const double dy = (s.posY[o + l] - s.posY[op + l]) * invLength;
            const double dz = (s.posZ[o + l] - s.posZ[op + l]) * invLength;

            // F = F_L + F_T.
            const double along = fx * dx + fy * dy + fz * dz;
            const double lx = along * dx, ly = along * dy, lz = along * dz;
            const double tx = fx - lx, ty = fy - ly, tz = fz - lz;
            const double transverse = std::sqrt(tx * tx + ty * ty + tz * tz);

            // Bending angle, eq. 10: tan a = |F_T| / (k L), as cos and sin without trigonometry.
            const double tangent = std::min(transverse / m.bendForce[o + l], kMaxTangent);
            const double cosA = 1.0 / std::sqrt(1.0 + tangent * tangent);
            const double sinA = tangent * cosA;

            // F_T in the parent's frame (inverse rotation by G_{i-1}), then its part across the
            // rest direction: the bend turns the rest direction towards it (SPEC 3.3).
            double gx, gy, gz;
            rotate(s.frameW[op + l], -s.frameX[op + l], -s.frameY[op + l], -s.frameZ[op + l], tx,
                   ty, tz, gx, gy, gz);
            const double rx = m.restX[o + l], ry = m.restY[o + l], rz = m.restZ[o + l];
            const double gr = gx * rx + gy * ry + gz * rz;
            const double bx = gx - gr * rx, by = gy - gr * ry, bz = gz - gr * rz;
            const double bNorm = std::sqrt(bx * bx + by * by + bz * bz);
            const double toward = bNorm > 0.0 ? sinA / bNorm : 0.0;
            const double along0 = bNorm > 0.0 ? cosA : 1.0;
            const double targetX = along0 * rx + toward * bx;
            const double targetY = along0 * ry + toward * by;
            const double targetZ = along0 * rz + toward * bz;

            // Relaxed update of the joint (SPEC 3.13). Both directions are within 90 degrees of
            // the rest direction, so the blend never vanishes.
            const double ex = (1.0 - w) * s.localX[o + l] + w * targetX;
            const double ey = (1.0 - w) * s.localY[o + l] + w * targetY;
            const double ez = (1.0 - w) * s.localZ[o + l] + w * targetZ;
            const double invE = 1.0 / std::sqrt(ex * ex + ey * ey + ez * ez);
            s.localX[o + l] = ex * invE;
            s.localY[o + l] = ey * invE;
            s.localZ[o + l] = ez * invE;

            // Moment M = L (d x F_T) (SPEC 3.4) and the force it transmits, eq. 12.
            const double mx = length * (dy * tz - dz * ty);
            const double my = length * (dz * tx - dx * tz);
            const double mz = length * (dx * ty - dy * tx);
            const double momentNorm = length * transverse;
            s.moment[o + l] = momentNorm;
            // N_{i-1}N_{i-2} = -(direction of segment i-1).
            const double px = parentX[l], py = parentY[l], pz = parentZ[l];
            const double parentLength = m.length[op + l];
            // (-p) x M
            const double cx = -(py * mz - pz * my);
            const double cy = -(pz * mx - px * mz);
            const double cz = -(px * my - py * mx);
            const double cNorm = std::sqrt(cx * cx + cy * cy + cz * cz);
            const double scaleM = cNorm > 0.0 ? momentNorm / (parentLength * cNorm) : 0.0;
            carryMX[l] = scaleM * cx;
            carryMY[l] = scaleM * cy;
            carryMZ[l] = scaleM * cz;
            carryLX[l] = lx;  // F_L passed down as the same world vector (SPEC 3.5)
            carryLY[l] = ly;
            carryLZ[l] = lz;
        }
    }
    // The root: what the chain carries plus the drag at the root itself (SPEC 3.7).
    _Pragma("GCC ivdep") for (int l = 0; l < W; ++l) {
        double fx, fy, fz;
        dragForce<kDrag>(c, m.dragArea[base + l], m.radius[base + l], s.velocityX[base + l],
                  s.velocityY[base + l], s.velocityZ[base + l], fx, fy, fz);
        s.rootForceX[laneBase + l] = fx + s.externalX[base + l] + carryLX[l] + carryMX[l];
        s.rootForceY[laneBase + l] = fy + s.externalY[base + l] + carryLY[l] + carryMY[l];
        s.rootForceZ[laneBase + l] = fz + s.externalZ[base + l] + carryLZ[l] + carryMZ[l];
        s.moment[base + l] = 0.0;
    }

    // 3. Rebuild root to top.
    double gw[W], gx[W], gy[W], gz[W], px[W], py[W], pz[W];
    _Pragma("GCC ivdep") for (int l = 0; l < W; ++l) {
        gw[l] = m.rootQw[laneBase + l];
        gx[l] = m.rootQx[laneBase + l];
        gy[l] = m.rootQy[laneBase + l];
        gz[l] = m.rootQz[laneBase + l];
        px[l] = s.posX[base + l] = m.rootX[laneBase + l];
        py[l] = s.posY[base + l] = m.rootY[laneBase + l];
        pz[l] = s.posZ[base + l] = m.rootZ[laneBase + l];
        s.frameW[base + l] = gw[l];
        s.frameX[base + l] = gx[l];
        s.frameY[base + l] = gy[l];
        s.frameZ[base + l] = gz[l];
    }
    for (int i = 1; i < n; ++i) {
        const std::size_t o = base + static_cast<std::size_t>(i) * W;
        _Pragma("GCC ivdep") for (int l = 0; l < W; ++l) {
            const double ex = s.localX[o + l], ey = s.localY[o + l], ez = s.localZ[o + l];
            double dx, dy, dz;
            rotate(gw[l], gx[l], gy[l], gz[l], ex, ey, ez, dx, dy, dz);
            const double length = m.length[o + l];
            px[l] += length * dx;
            py[l] += length * dy;
            pz[l] += length * dz;
            s.posX[o + l] = px[l];
            s.posY[o + l] = py[l];
            s.posZ[o + l] = pz[l];
            // Minimal rotation rest -> local: q = (1 + r.e, r x e) / |.|. r.e > 0 always here.
            const double rx = m.restX[o + l], ry = m.restY[o + l], rz = m.restZ[o + l];
            double qw = 1.0 + rx * ex + ry * ey + rz * ez;
            double qx = ry * ez - rz * ey, qy = rz * ex - rx * ez, qz = rx * ey - ry * ex;
            qw = std::max(qw, 1e-300);
            const double invQ = 1.0 / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
            qw *= invQ;
            qx *= invQ;
            qy *= invQ;
            qz *= invQ;
            // G_i = G_{i-1} * q
            const double nw = gw[l] * qw - gx[l] * qx - gy[l] * qy - gz[l] * qz;
            const double nx = gw[l] * qx + gx[l] * qw + gy[l] * qz - gz[l] * qy;
            const double ny = gw[l] * qy - gx[l] * qz + gy[l] * qw + gz[l] * qx;
            const double nz = gw[l] * qz + gx[l] * qy - gy[l] * qx + gz[l] * qw;
            gw[l] = nw;
            gx[l] = nx;
            gy[l] = ny;
            gz[l] = nz;
            s.frameW[o + l] = nw;
            s.frameX[o + l] = nx;
            s.frameY[o + l] = ny;
            s.frameZ[o + l] = nz;
        }
    }
}

}  // namespace

void paperStepBlock(const FiberBlock& block, const FiberModel& model, FiberState& state,
                    const FieldSnapshot& field, const SolverConstants& constants) {
    if (constants.drag == DragModel::Linear) {
        stepBlock<DragModel::Linear>(block, model, state, field, constants);
    } else {
        stepBlock<DragModel::Quadratic>(block, model, state, field, constants);
    }
}

}  // namespace anemone::detail
