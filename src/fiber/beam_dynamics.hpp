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
// The system is symmetric positive definite: a Cholesky factorisation solves it. Built in
// O(n^2) per fiber from suffix sums of the weights and their first and second moments, solved in
// O(n^3): meant for calibrated fibers of tens of nodes, not for a meadow's millions.
#pragma once

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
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

struct BeamScratch {
    std::vector<double> matrix, massMatrix, rhs;
    struct Moments {
        double weight = 0.0, squared = 0.0;  // sum w, sum w |x|^2
        Vec3 first{0, 0, 0};                 // sum w x
        glm::dmat3 second{0.0};              // sum w x x^T
    };
    std::vector<Moments> mass, damped;  // suffix sums from node j to the top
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
/// node i + 1): their rates and bends are updated in place. `structuralDamping` is each joint's
/// damping ratio against its own spring and its diagonal inertia. False (nothing moved) if the
/// system was not solvable.
inline bool stepBeamJoints(std::vector<BeamJoint>& joints, const std::vector<BeamNode>& nodes,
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

}  // namespace anemone::detail
