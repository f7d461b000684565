// The solver's data layout: fibers of one node count packed side by side in SIMD lanes.
//
// Lane l of block b is one fiber; every per-node array is indexed
//     block.base + node * kLanes + lane
// so that the inner loop of every stage runs over kLanes fibers at the same node, contiguous in
// memory (structure of arrays). Unused lanes of a partly filled block repeat lane 0's fiber; their
// results are never read. Threads split the blocks, never one chain.
#pragma once

#include <anemone/world.hpp>

#include <array>
#include <cstddef>
#include <vector>

namespace anemone::detail {

inline constexpr int kLanes = 8;  // 8 doubles: one AVX-512 register, two AVX2 registers

struct FiberBlock {
    std::size_t base = 0;      ///< first slot of node 0
    std::size_t laneBase = 0;  ///< first entry of the per-lane arrays (block index * kLanes)
    int nodeCount = 0;
    int activeLanes = 0;
    std::array<FiberId, kLanes> fibers{};  ///< fibers[l] for l < activeLanes
};

/// What a fiber is: constant once packed. Per-slot arrays (nslot x 1), per-lane arrays
/// (nblock * kLanes x 1).
struct FiberModel {
    std::vector<FiberBlock> blocks;
    // Rest direction of the segment N_{i-1}N_i in the fiber's root frame (unit). Node 0 holds
    // segment 1's, the root's axis.
    std::vector<double> restX, restY, restZ;
    std::vector<double> length;        ///< L_i, m; node 0 holds L_1 (SPEC 3.7)
    std::vector<double> radius;        ///< r_i, m
    std::vector<double> bendForce;     ///< k_i L_i = r_i^n K L_i, N (eq. 10-11)
    std::vector<double> dragArea;      ///< A_i = 1/2 rho L_i r_i, kg/m (eq. 9); node 0 uses L_1
    // Root position (m) and orientation (unit quaternion w, x, y, z) per lane.
    std::vector<double> rootX, rootY, rootZ, rootQw, rootQx, rootQy, rootQz;
    // The root's axis in the world (root orientation applied to node 0's rest direction).
    std::vector<double> rootAxisX, rootAxisY, rootAxisZ;

    [[nodiscard]] std::size_t slotCount() const { return length.size(); }
};

/// What changes every step. Per-slot arrays unless marked per lane.
struct FiberState {
    std::vector<double> posX, posY, posZ;     ///< node positions, world, m
    /// Direction of segment i in the frame of node i-1 (unit): the joint's state (SPEC 3.2).
    std::vector<double> localX, localY, localZ;
    /// Frame G_i of node i (unit quaternion): maps the rest shape's directions to the current
    /// ones, built from the root by minimal rotations (twist-free, SPEC 3.14-3.15).
    std::vector<double> frameW, frameX, frameY, frameZ;
    std::vector<double> externalX, externalY, externalZ;  ///< host forces, N
    std::vector<double> velocityX, velocityY, velocityZ;  ///< V(N_i) of the last step, m/s
    std::vector<double> moment;                           ///< |M(N_i)| = |F_T| L_i, N m
    std::vector<double> rootForceX, rootForceY, rootForceZ;  ///< per lane, N
};

struct SolverConstants {
    double relaxation = 0.5;  ///< per-step fraction (already adapted to dt)
    DragModel drag = DragModel::Linear;
    double density = 1025.0;
    double viscosity = 1.15e-3;
};

/// One step of the paper's algorithm (section 4) for one block: sample the field, the
/// top-to-root force pass (eq. 9-13), then rebuild positions root to top.
void paperStepBlock(const FiberBlock& block, const FiberModel& model, FiberState& state,
                    const FieldSnapshot& field, const SolverConstants& constants);

}  // namespace anemone::detail
