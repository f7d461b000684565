// The rotations a chain is built from, written once for any scalar type Real (double, the
// reference; float, the fast path): quaternions as four scalars, so that the lane loops that use
// them vectorise. Shared by the solver's pass, the interpolated fibers and the contact response.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "fiber_blocks.hpp"

namespace anemone::detail {

/// A unit quaternion (w, x, y, z): a node's frame, or a joint's turn.
template <class Real>
struct Rotation {
    Real w, x, y, z;
};

/// v rotated by the unit quaternion (qw, qx, qy, qz): v + 2w (u x v) + 2 u x (u x v).
template <class Real>
inline void rotate(Real qw, Real qx, Real qy, Real qz, Real vx, Real vy, Real vz, Real& ox,
                   Real& oy, Real& oz) {
    const Real tx = Real(2) * (qy * vz - qz * vy);
    const Real ty = Real(2) * (qz * vx - qx * vz);
    const Real tz = Real(2) * (qx * vy - qy * vx);
    ox = vx + qw * tx + (qy * tz - qz * ty);
    oy = vy + qw * ty + (qz * tx - qx * tz);
    oz = vz + qw * tz + (qx * ty - qy * tx);
}

/// The smallest positive normal number: keeps the minimal rotation's w off zero at 180 degrees.
template <class Real>
inline constexpr Real kTiny = std::numeric_limits<Real>::min();

/// The joint's turn, minimalRotation(r -> e) (r the rest direction, e the joint's direction,
/// r.e > -1): the shortest rotation taking r to e, so twist-free.
template <class Real>
inline Rotation<Real> minimalRotation(Real rx, Real ry, Real rz, Real ex, Real ey, Real ez) {
    const Real qw = std::max(Real(1) + rx * ex + ry * ey + rz * ez, kTiny<Real>);
    const Real qx = ry * ez - rz * ey, qy = rz * ex - rx * ez, qz = rx * ey - ry * ex;
    const Real invQ = Real(1) / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    return {qw * invQ, qx * invQ, qy * invQ, qz * invQ};
}

/// frame * turn: the frame of node i from the frame of node i-1 and the turn of joint i.
template <class Real>
inline Rotation<Real> compose(Rotation<Real> frame, Rotation<Real> turn) {
    const Rotation<Real>& g = frame;
    const Rotation<Real>& q = turn;
    return {g.w * q.w - g.x * q.x - g.y * q.y - g.z * q.z,
            g.w * q.x + g.x * q.w + g.y * q.z - g.z * q.y,
            g.w * q.y - g.x * q.z + g.y * q.w + g.z * q.x,
            g.w * q.z + g.x * q.y - g.y * q.x + g.z * q.w};
}

/// The frame of node i from the frame of node i-1, turned by the joint (rest direction r, joint
/// direction e).
template <class Real>
inline Rotation<Real> advanceFrame(Rotation<Real> frame, Real rx, Real ry, Real rz, Real ex,
                                   Real ey, Real ez) {
    return compose(frame, minimalRotation(rx, ry, rz, ex, ey, ez));
}

/// Stores a node's position (relative to the root) and frame: the scalar paths (contacts,
/// interpolated fibers).
template <class Real>
inline void storeNode(FiberStateT<Real>& state, std::size_t slot, Vec3 position,
                      Rotation<Real> frame) {
    state.posX[slot] = static_cast<Real>(position.x);
    state.posY[slot] = static_cast<Real>(position.y);
    state.posZ[slot] = static_cast<Real>(position.z);
    state.frameW[slot] = frame.w;
    state.frameX[slot] = frame.x;
    state.frameY[slot] = frame.y;
    state.frameZ[slot] = frame.z;
}

}  // namespace anemone::detail
