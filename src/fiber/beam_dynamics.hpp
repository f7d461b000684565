// The dynamic mode under the beam law (docs/validation.md#dynamics): the chain of point masses
// with rotational springs E I / l at its joints, moved by one linearly implicit (backward Euler)
// step of its equations of motion in joint space.
//
// A joint i (at node i-1) bends about an axis across its rest direction: two degrees of freedom,
// a bend phi_i (a rotation vector, |phi| = the turn) and a rate omega_i. Node j moves with
// v_j = sum_{i <= j} omega_i x (N_j - N_{i-1}), so the kinetic energy gives the joint-space mass
// matrix M_ik = sum_{j >= max(i,k)} m_j K(N_j - N_{i-1}, N_j - N_{k-1}), K(a, b) = (a.b) 1 - b a^T
// (m_j with the water's added mass), and the drag on a moving node the damping D, the same sum
// with the drag's slope. The springs pull phi towards phi_t = l / (E I) M_i, the quasi-static
// bend of the loads' moment (the beam chain's), so at rest the fiber takes the beam law's
// static shape. Backward Euler, linearised at the current shape (the velocity-product terms,
// second order in the rates, are left out):
//
//     (M + h D + h^2 K) omega+ = M omega - h K (phi - phi_t),   phi+ = phi + h omega+.
//
// The system is symmetric positive definite. stepBeamJoints solves it in O(n) per fiber by the
// articulated-body recursion (Featherstone's, for a chain of point masses on two-axis joints):
// every spatial quantity is taken about the fiber's root, so none is ever transformed, and the
// recursion is Gaussian elimination of the chain from its tip. denseBeamStep builds the same
// matrix in full and factorises it (O(n^3)): the reference the tests hold the recursion to.
#pragma once

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "../core/vectorize.hpp"

namespace anemone::detail {

/// One fiber's joints, gathered in double by the pass (world vectors; the joint's frame is its
/// parent node's).
struct BeamJoint {
    Vec3 pivot;                           ///< N_{i-1}, relative to the root, m
    Vec3 axisU, axisV;                    ///< the two bend axes, across the rest direction, world
    double stiffness = 0.0;               ///< E I / l, N m per rad
    double phiU = 0.0, phiV = 0.0;        ///< the bend now, rad, on axisU / axisV
    double targetU = 0.0, targetV = 0.0;  ///< the loads' quasi-static bend, rad
    double rateU = 0.0, rateV = 0.0;      ///< rad/s
};

/// The node a joint's weights sit on (node i for joint i): position, mass (kg, with the added
/// mass) and drag slope (kg/s).
struct BeamNode {
    Vec3 position;
    double mass = 0.0, dragSlope = 0.0;
};

/// A spatial (6D) vector about the root: (angular, linear velocity of the point at the root), or
/// its dual; and a symmetric spatial inertia.
using Spatial = std::array<double, 6>;
using SpatialMatrix = std::array<double, 36>;

struct BeamScratch {
    // The dense reference.
    std::vector<double> matrix, massMatrix, rhs;
    struct Moments {
        double weight = 0.0, squared = 0.0;  // sum w, sum w |x|^2
        Vec3 first{0, 0, 0};                 // sum w x
        glm::dmat3 second{0.0};              // sum w x x^T
    };
    std::vector<Moments> mass, damped;  // suffix sums from node j to the top
    // The recursion, per joint.
    struct Articulated {
        std::array<double, 12> u{};  // U = A S (6 x 2, row-major)
        std::array<double, 4> dInverse{};
        std::array<double, 2> force{};  // u = b + S^T beta
    };
    std::vector<Articulated> joints;
    std::vector<Spatial> velocity;  // V_j, the old rates' spatial velocity of segment j
};

namespace beam {

// sum_{j >= k} w_j K(x_j - p, x_j - q) from the suffix sums at k.
inline glm::dmat3 weightedLever(const BeamScratch::Moments& s, Vec3 p, Vec3 q) {
    const double dot = s.squared - glm::dot(s.first, p + q) + s.weight * glm::dot(p, q);
    // sum w (x - q)(x - p)^T; glm's outerProduct(c, r) is c r^T.
    const glm::dmat3 outer = s.second - glm::outerProduct(s.first, p) -
                             glm::outerProduct(q, s.first) + s.weight * glm::outerProduct(q, p);
    return glm::dmat3(dot) - outer;
}

// B_i^T m B_k for the 2x2 block between joints i and k.
inline void block(const glm::dmat3& m, const BeamJoint& a, const BeamJoint& b, double out[4]) {
    const Vec3 mu = m * b.axisU, mv = m * b.axisV;
    out[0] = glm::dot(a.axisU, mu);
    out[1] = glm::dot(a.axisU, mv);
    out[2] = glm::dot(a.axisV, mu);
    out[3] = glm::dot(a.axisV, mv);
}

// Solves the symmetric positive definite system a x = b in place (b becomes x); a is
// overwritten by its Cholesky factor. False if it is not positive definite (a non-finite input).
inline bool choleskySolve(std::vector<double>& a, std::vector<double>& b, std::size_t n) {
    for (std::size_t j = 0; j < n; ++j) {
        double d = a[j * n + j];
        for (std::size_t k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0.0)) return false;
        d = std::sqrt(d);
        a[j * n + j] = d;
        for (std::size_t i = j + 1; i < n; ++i) {
            double v = a[i * n + j];
            for (std::size_t k = 0; k < j; ++k) v -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = v / d;
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        double v = b[i];
        for (std::size_t k = 0; k < i; ++k) v -= a[i * n + k] * b[k];
        b[i] = v / a[i * n + i];
    }
    for (std::size_t i = n; i-- > 0;) {
        double v = b[i];
        for (std::size_t k = i + 1; k < n; ++k) v -= a[k * n + i] * b[k];
        b[i] = v / a[i * n + i];
    }
    return true;
}

}  // namespace beam

/// One step of `h` seconds for the joints of one fiber (joints[i] for joint i + 1, nodes[i] for
/// node i + 1) by the dense matrix: their rates and bends are updated in place.
/// `structuralDamping` is each joint's damping ratio against its own spring and the inertia of
/// everything above it. False (nothing moved) if the system was not solvable.
inline bool denseBeamStep(std::vector<BeamJoint>& joints, const std::vector<BeamNode>& nodes,
                          double h, double structuralDamping, BeamScratch& scratch) {
    const std::size_t count = joints.size();
    const std::size_t n = 2 * count;
    scratch.mass.assign(count + 1, {});
    scratch.damped.assign(count + 1, {});
    for (std::size_t j = count; j-- > 0;) {
        const BeamNode& node = nodes[j];
        auto add = [&](BeamScratch::Moments& to, const BeamScratch::Moments& above, double w) {
            to.weight = above.weight + w;
            to.squared = above.squared + w * glm::dot(node.position, node.position);
            to.first = above.first + w * node.position;
            to.second = above.second + w * glm::outerProduct(node.position, node.position);
        };
        add(scratch.mass[j], scratch.mass[j + 1], node.mass);
        add(scratch.damped[j], scratch.damped[j + 1], node.mass + h * node.dragSlope);
    }
    scratch.matrix.assign(n * n, 0.0);
    scratch.massMatrix.assign(n * n, 0.0);
    scratch.rhs.assign(n, 0.0);
    double b[4], m[4];
    for (std::size_t i = 0; i < count; ++i) {
        for (std::size_t k = i; k < count; ++k) {  // the sums run over the nodes above both
            beam::block(beam::weightedLever(scratch.damped[k], joints[i].pivot, joints[k].pivot),
                        joints[i], joints[k], b);
            beam::block(beam::weightedLever(scratch.mass[k], joints[i].pivot, joints[k].pivot),
                        joints[i], joints[k], m);
            for (int r = 0; r < 2; ++r) {
                for (int c = 0; c < 2; ++c) {
                    const std::size_t row = 2 * i + r, column = 2 * k + c;
                    scratch.matrix[row * n + column] = scratch.matrix[column * n + row] =
                        b[2 * r + c];
                    scratch.massMatrix[row * n + column] = scratch.massMatrix[column * n + row] =
                        m[2 * r + c];
                }
            }
        }
    }
    for (std::size_t i = 0; i < count; ++i) {
        const BeamJoint& joint = joints[i];
        const std::size_t u = 2 * i, v = u + 1;
        const double inertia =
            0.5 * (scratch.massMatrix[u * n + u] + scratch.massMatrix[v * n + v]);
        const double damping = 2.0 * structuralDamping * std::sqrt(joint.stiffness * inertia);
        const double diagonal = h * h * joint.stiffness + h * damping;
        scratch.matrix[u * n + u] += diagonal;
        scratch.matrix[v * n + v] += diagonal;
        scratch.rhs[u] = -h * joint.stiffness * (joint.phiU - joint.targetU);
        scratch.rhs[v] = -h * joint.stiffness * (joint.phiV - joint.targetV);
    }
    for (std::size_t row = 0; row < n; ++row) {
        double sum = 0.0;
        for (std::size_t k = 0; k < count; ++k) {
            sum += scratch.massMatrix[row * n + 2 * k] * joints[k].rateU +
                   scratch.massMatrix[row * n + 2 * k + 1] * joints[k].rateV;
        }
        scratch.rhs[row] += sum;
    }
    if (!beam::choleskySolve(scratch.matrix, scratch.rhs, n)) return false;
    for (std::size_t i = 0; i < count; ++i) {
        BeamJoint& joint = joints[i];
        joint.rateU = scratch.rhs[2 * i];
        joint.rateV = scratch.rhs[2 * i + 1];
        joint.phiU += h * joint.rateU;
        joint.phiV += h * joint.rateV;
    }
    return true;
}

namespace beam {

// S of a joint: a turn about the pivot p at a rate on its two axes moves the segment with the
// spatial velocity (B w, p x B w). Column c of the 6 x 2 matrix.
inline Spatial motion(const BeamJoint& joint, int c) {
    const Vec3 axis = c == 0 ? joint.axisU : joint.axisV;
    const Vec3 linear = glm::cross(joint.pivot, axis);
    return {axis.x, axis.y, axis.z, linear.x, linear.y, linear.z};
}

// The spatial inertia of a point mass w at x, added to `to`: w P^T P, P = [-[x]_x, 1] (the point's
// velocity is v_O + Omega x x = P V).
inline void addPointInertia(SpatialMatrix& to, Vec3 x, double w) {
    // Rows of P: P_r = (-[x]_x row r, e_r).
    const double p[3][6] = {{0.0, x.z, -x.y, 1.0, 0.0, 0.0},
                            {-x.z, 0.0, x.x, 0.0, 1.0, 0.0},
                            {x.y, -x.x, 0.0, 0.0, 0.0, 1.0}};
    for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) {
            to[std::size_t(6 * a + b)] +=
                w * (p[0][a] * p[0][b] + p[1][a] * p[1][b] + p[2][a] * p[2][b]);
        }
    }
}

inline Spatial times(const SpatialMatrix& m, const Spatial& v) {
    Spatial out{};
    for (int a = 0; a < 6; ++a) {
        double sum = 0.0;
        for (int b = 0; b < 6; ++b) sum += m[std::size_t(6 * a + b)] * v[std::size_t(b)];
        out[std::size_t(a)] = sum;
    }
    return out;
}

inline double dot(const Spatial& a, const Spatial& b) {
    double sum = 0.0;
    for (std::size_t k = 0; k < 6; ++k) sum += a[k] * b[k];
    return sum;
}

}  // namespace beam

/// The same step as denseBeamStep, in O(n): the articulated-body recursion.
///
/// With V_k = V_{k-1} + S_k w_k the spatial velocity of segment k (about the root) and I_k the
/// spatial inertia of node k, the system is the minimum over the rates of
/// sum_k 1/2 V_k^T I_k V_k + 1/2 d_k |w_k|^2 - b_k . w_k. Eliminating w_top, then w_top-1, ...
/// leaves a cost 1/2 V^T A_k V - beta_k . V of the parent's velocity, with (Ahat = I_k + A_{k+1},
/// U = Ahat S, D = S^T U + d, u = b_k + S^T beta_{k+1}) A_k = Ahat - U D^-1 U^T and
/// beta_k = beta_{k+1} - U D^-1 u; going up again, w_k = D^-1 (u - U^T V_{k-1}).
inline bool stepBeamJoints(std::vector<BeamJoint>& joints, const std::vector<BeamNode>& nodes,
                           double h, double structuralDamping, BeamScratch& scratch) {
    const std::size_t count = joints.size();
    scratch.joints.resize(count);
    scratch.velocity.resize(count);
    // The right-hand side's momentum: M w_old = J^T W_m J w_old, from the old rates' velocities
    // (up the chain) and the momenta of the nodes above each joint (down the chain).
    Spatial v{};
    for (std::size_t k = 0; k < count; ++k) {
        for (int c = 0; c < 2; ++c) {
            const Spatial s = beam::motion(joints[k], c);
            const double rate = c == 0 ? joints[k].rateU : joints[k].rateV;
            for (std::size_t e = 0; e < 6; ++e) v[e] += s[e] * rate;
        }
        scratch.velocity[k] = v;
    }
    SpatialMatrix damped{}, rigid{};  // A_{k+1} (articulated, mass + h slope); rigid mass above
    Spatial beta{}, momentum{};       // beta_{k+1}; sum of the momenta I^m_j V_j above
    for (std::size_t k = count; k-- > 0;) {
        const BeamNode& node = nodes[k];
        BeamJoint& joint = joints[k];
        BeamScratch::Articulated& a = scratch.joints[k];
        beam::addPointInertia(damped, node.position, node.mass + h * node.dragSlope);
        beam::addPointInertia(rigid, node.position, node.mass);
        SpatialMatrix single{};
        beam::addPointInertia(single, node.position, node.mass);
        const Spatial own = beam::times(single, scratch.velocity[k]);
        for (std::size_t e = 0; e < 6; ++e) momentum[e] += own[e];
        const Spatial s[2] = {beam::motion(joint, 0), beam::motion(joint, 1)};
        const Spatial u0 = beam::times(damped, s[0]), u1 = beam::times(damped, s[1]);
        for (std::size_t e = 0; e < 6; ++e) {
            a.u[2 * e] = u0[e];
            a.u[2 * e + 1] = u1[e];
        }
        const double inertia = 0.5 * (beam::dot(s[0], beam::times(rigid, s[0])) +
                                      beam::dot(s[1], beam::times(rigid, s[1])));
        const double damping = 2.0 * structuralDamping * std::sqrt(joint.stiffness * inertia);
        const double diagonal = h * h * joint.stiffness + h * damping;
        const double d00 = beam::dot(s[0], u0) + diagonal, d01 = beam::dot(s[0], u1);
        const double d11 = beam::dot(s[1], u1) + diagonal;
        const double determinant = d00 * d11 - d01 * d01;
        if (!(determinant > 0.0) || !(d00 > 0.0)) return false;
        a.dInverse = {d11 / determinant, -d01 / determinant, -d01 / determinant, d00 / determinant};
        a.force = {-h * joint.stiffness * (joint.phiU - joint.targetU) + beam::dot(s[0], momentum) +
                       beam::dot(s[0], beta),
                   -h * joint.stiffness * (joint.phiV - joint.targetV) + beam::dot(s[1], momentum) +
                       beam::dot(s[1], beta)};
        // D^-1 u, then beta_k = beta_{k+1} - U D^-1 u and A_k = Ahat - U D^-1 U^T.
        const double x0 = a.dInverse[0] * a.force[0] + a.dInverse[1] * a.force[1];
        const double x1 = a.dInverse[2] * a.force[0] + a.dInverse[3] * a.force[1];
        for (std::size_t e = 0; e < 6; ++e) beta[e] -= a.u[2 * e] * x0 + a.u[2 * e + 1] * x1;
        for (std::size_t r = 0; r < 6; ++r) {
            const double ur0 = a.u[2 * r], ur1 = a.u[2 * r + 1];
            const double w0 = ur0 * a.dInverse[0] + ur1 * a.dInverse[2];  // (U D^-1) row r
            const double w1 = ur0 * a.dInverse[1] + ur1 * a.dInverse[3];
            for (std::size_t c = 0; c < 6; ++c)
                damped[6 * r + c] -= w0 * a.u[2 * c] + w1 * a.u[2 * c + 1];
        }
    }
    Spatial parent{};  // V_{k-1} with the new rates
    for (std::size_t k = 0; k < count; ++k) {
        BeamJoint& joint = joints[k];
        const BeamScratch::Articulated& a = scratch.joints[k];
        double r0 = a.force[0], r1 = a.force[1];
        for (std::size_t e = 0; e < 6; ++e) {
            r0 -= a.u[2 * e] * parent[e];
            r1 -= a.u[2 * e + 1] * parent[e];
        }
        joint.rateU = a.dInverse[0] * r0 + a.dInverse[1] * r1;
        joint.rateV = a.dInverse[2] * r0 + a.dInverse[3] * r1;
        for (int c = 0; c < 2; ++c) {
            const Spatial s = beam::motion(joint, c);
            const double rate = c == 0 ? joint.rateU : joint.rateV;
            for (std::size_t e = 0; e < 6; ++e) parent[e] += s[e] * rate;
        }
        joint.phiU += h * joint.rateU;
        joint.phiV += h * joint.rateV;
    }
    return std::isfinite(parent[0]) && std::isfinite(parent[3]);
}

}  // namespace anemone::detail
