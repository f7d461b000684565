// A best-case kernel, not the solver: it calibrates the machine. The performance issue quotes
// the speed of "a kernel written only to find the limit" on its machine (fibers in lanes, 32 per
// block, structure of arrays, float, 2 threads, the paper's scene under 1 current + 2 local
// singularities, the whole step in about 130 flops per node). This is such a kernel, so that the
// same limit can be measured on whatever machine runs the benchmarks (docs/performance.md).
//
// Per node and step it does what the paper's step does in its simplest form: the field (a
// uniform current plus a Source and a Hole, eq. 1-2), linear drag (eq. 9) and weight, the split
// of the net force along and across the segment, tan a = |F_T| / (k L), the joint relaxed
// halfway towards its target, the whole force passed to the node below, and the rebuild from the
// root. Joints are world directions: no frames, no turn limit, no guards, no breaking, no
// anchoring, no culling, none of the solver's bookkeeping. Its results are not checked against
// anything; it is only timed.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "core/vectorize.hpp"

namespace {

constexpr int kLanes = 32;  // fibers per block, as the kernel
constexpr int kNodes = 10;  // the paper's tentacles

struct Singularity {
    float x, y, z, phi, core;
};

struct LimitScene {
    std::size_t blocks = 0;
    // Per node slot (block * kNodes * kLanes + node * kLanes + lane).
    std::vector<float> posX, posY, posZ, dirX, dirY, dirZ;
    std::vector<float> rootX, rootY, rootZ;  // per lane
    // Per node of the shared shape.
    float restX[kNodes], restY[kNodes], restZ[kNodes], length[kNodes], compliance[kNodes],
        dragArea[kNodes], weight[kNodes];
    float currentX = 0.15f, currentY = 0.0f, currentZ = 0.0f;
    Singularity radial[2] = {{0.3f, 0.2f, 0.15f, 0.002f, 0.5f},
                             {-0.3f, -0.2f, 0.15f, -0.002f, 0.5f}};

    explicit LimitScene(std::size_t fibers) : blocks((fibers + kLanes - 1) / kLanes) {
        const std::size_t slots = blocks * kNodes * kLanes;
        for (auto* v : {&posX, &posY, &posZ, &dirX, &dirY, &dirZ}) v->assign(slots, 0.0f);
        for (auto* v : {&rootX, &rootY, &rootZ}) v->assign(blocks * kLanes, 0.0f);
        for (int i = 0; i < kNodes; ++i) {
            restX[i] = 0.0f;
            restY[i] = 0.0f;
            restZ[i] = 1.0f;
            length[i] = 0.01f;
            const float radius = 0.004f * (1.0f - 0.07f * static_cast<float>(i));
            compliance[i] = 1.0f / (radius * radius * radius * 1e7f * length[i]);
            dragArea[i] = 0.5f * 1025.0f * length[i] * radius;
            weight[i] = -9.81f * 50.0f * 3.14159f * radius * radius * length[i];
        }
        for (std::size_t f = 0; f < blocks * kLanes; ++f) {
            rootX[f] = 0.02f * static_cast<float>(f % 36) - 0.36f;
            rootY[f] = 0.02f * static_cast<float>(f / 36) - 0.41f;
        }
        for (std::size_t b = 0; b < blocks; ++b) {
            for (int i = 0; i < kNodes; ++i) {
                for (int l = 0; l < kLanes; ++l) {
                    const std::size_t o = (b * kNodes + static_cast<std::size_t>(i)) * kLanes +
                                          static_cast<std::size_t>(l);
                    dirZ[o] = 1.0f;
                    posZ[o] = 0.01f * static_cast<float>(i);
                }
            }
        }
    }

    void stepBlock(std::size_t b) {
        const std::size_t base = b * kNodes * kLanes;
        const float* rx = &rootX[b * kLanes];
        const float* ry = &rootY[b * kLanes];
        const float* rz = &rootZ[b * kLanes];
        float vx[kNodes][kLanes], vy[kNodes][kLanes], vz[kNodes][kLanes];
        for (int i = 0; i < kNodes; ++i) {  // the field
            const std::size_t o = base + static_cast<std::size_t>(i) * kLanes;
            ANEMONE_INDEPENDENT_ITERATIONS
            for (int l = 0; l < kLanes; ++l) {
                const float px = rx[l] + posX[o + l], py = ry[l] + posY[o + l],
                            pz = rz[l] + posZ[o + l];
                float x = currentX, y = currentY, z = currentZ;
                for (const Singularity& s : radial) {
                    const float dx = px - s.x, dy = py - s.y, dz = pz - s.z;
                    const float d2 = dx * dx + dy * dy + dz * dz;
                    const float scale = s.phi / ((s.core + d2) * std::sqrt(d2));
                    x += scale * dx;
                    y += scale * dy;
                    z += scale * dz;
                }
                vx[i][l] = x;
                vy[i][l] = y;
                vz[i][l] = z;
            }
        }
        float carryX[kLanes] = {}, carryY[kLanes] = {}, carryZ[kLanes] = {};
        for (int i = kNodes - 1; i >= 1; --i) {  // top to root
            const std::size_t o = base + static_cast<std::size_t>(i) * kLanes;
            ANEMONE_INDEPENDENT_ITERATIONS
            for (int l = 0; l < kLanes; ++l) {
                const float fx = dragArea[i] * vx[i][l] + carryX[l];
                const float fy = dragArea[i] * vy[i][l] + carryY[l];
                const float fz = dragArea[i] * vz[i][l] + weight[i] + carryZ[l];
                const float dx = dirX[o + l], dy = dirY[o + l], dz = dirZ[o + l];
                const float along = fx * dx + fy * dy + fz * dz;
                const float tx = fx - along * dx, ty = fy - along * dy, tz = fz - along * dz;
                // target = normalize(r + tan a * F_T / |F_T|) = normalize(r + compliance * F_T)
                float ex = restX[i] + compliance[i] * tx, ey = restY[i] + compliance[i] * ty,
                      ez = restZ[i] + compliance[i] * tz;
                const float invTarget = 1.0f / std::sqrt(ex * ex + ey * ey + ez * ez);
                ex = 0.5f * (dx + ex * invTarget);
                ey = 0.5f * (dy + ey * invTarget);
                ez = 0.5f * (dz + ez * invTarget);
                const float invE = 1.0f / std::sqrt(ex * ex + ey * ey + ez * ez);
                dirX[o + l] = ex * invE;
                dirY[o + l] = ey * invE;
                dirZ[o + l] = ez * invE;
                carryX[l] = fx;
                carryY[l] = fy;
                carryZ[l] = fz;
            }
        }
        for (int i = 1; i < kNodes; ++i) {  // rebuild
            const std::size_t o = base + static_cast<std::size_t>(i) * kLanes;
            ANEMONE_INDEPENDENT_ITERATIONS
            for (int l = 0; l < kLanes; ++l) {
                posX[o + l] = posX[o - kLanes + l] + length[i] * dirX[o + l];
                posY[o + l] = posY[o - kLanes + l] + length[i] * dirY[o + l];
                posZ[o + l] = posZ[o - kLanes + l] + length[i] * dirZ[o + l];
            }
        }
    }
};

// range(0) threads. The paper's scene: 1,476 fibers of 10 nodes, 14,760 nodes.
void limitKernel(benchmark::State& state) {
    constexpr std::size_t kFibers = 36 * 41;
    LimitScene scene(kFibers);
    tbb::task_arena arena(static_cast<int>(state.range(0)));
    auto step = [&] {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, scene.blocks, 1),
                              [&](const tbb::blocked_range<std::size_t>& r) {
                                  for (std::size_t b = r.begin(); b != r.end(); ++b)
                                      scene.stepBlock(b);
                              });
        });
    };
    for (int i = 0; i < 5; ++i) step();
    for (auto _ : state) {
        step();
        benchmark::DoNotOptimize(scene.posX.data());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kFibers * kNodes));
}
BENCHMARK(limitKernel)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
