// Two of the solver's loops measured alone, in L1, for reading the solver's profile
// (docs/performance.md, "The loops measured alone"): what a loop costs with its exact arithmetic,
// with one division fewer, and with no square root or division at all (wrong maths, timing only:
// the floor that the divider's work sits on). The arithmetic is that of src/fiber/fiber_solver.cpp
// (the targets loop) and src/field/field_kernels.hpp (a Source's term of eq. 2) at commit d6f1a75,
// written out here so that each variant can differ by one line; the solver is the reference.
// Not part of the build; by hand, once per vector width (W = 256 or 512), pinned to one core:
//   g++ -O3 -march=native -mprefer-vector-width=W -fno-math-errno -fno-trapping-math
//       -o /tmp/loop-probe-W tools/probe/loop_probe.cpp
//   taskset -c 1 /tmp/loop-probe-W
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace {

constexpr int kLanes = 16;  // the float fast path's block width
constexpr int kNodes = 10;  // the paper's tentacles
constexpr int kSlots = kNodes * kLanes;
#define PROBE_LANES _Pragma("GCC ivdep") _Pragma("GCC unroll 1") for (int l = 0; l < kLanes; ++l)

// v rotated by the unit quaternion (w, x, y, z), as the solver's rotate().
inline void rotate(float qw, float qx, float qy, float qz, float vx, float vy, float vz, float& ox,
                   float& oy, float& oz) {
    const float tx = 2.0f * (qy * vz - qz * vy);
    const float ty = 2.0f * (qz * vx - qx * vz);
    const float tz = 2.0f * (qx * vy - qy * vx);
    ox = vx + qw * tx + (qy * tz - qz * ty);
    oy = vy + qw * ty + (qz * tx - qx * tz);
    oz = vz + qw * tz + (qx * ty - qy * tx);
}

// One block's arrays, 64-byte aligned, small enough to stay in L1 (about 10 KiB).
struct Block {
    alignas(64) float acrossX[kSlots], acrossY[kSlots], acrossZ[kSlots], acrossNorm[kSlots];
    alignas(64) float frameW[kSlots], frameX[kSlots], frameY[kSlots], frameZ[kSlots];
    alignas(64) float restX[kSlots], restY[kSlots], restZ[kSlots], compliance[kSlots];
    alignas(64) float targetX[kSlots], targetY[kSlots], targetZ[kSlots];
};

enum class Divider { Exact, OneLess, None };

// The joints' targets (the solver's loop 2): tan a, F_T's unit direction turned into the parent's
// frame, its part across the rest direction, the unit target cos(a) (r + T).
template <Divider kDivider>
__attribute__((noinline)) void targets(Block& b, unsigned* clamps) {
    for (int i = kNodes - 1; i >= 1; --i) {
        const int o = i * kLanes, op = o - kLanes;
        PROBE_LANES {
            const int k = o + l;
            const float raw = b.acrossNorm[k] * b.compliance[k];
            clamps[l] += raw > 1e18f ? 1u : 0u;
            const float tangent = std::min(raw, 1e18f);
            float gx, gy, gz;
            rotate(b.frameW[op + l], -b.frameX[op + l], -b.frameY[op + l], -b.frameZ[op + l],
                   b.acrossX[k], b.acrossY[k], b.acrossZ[k], gx, gy, gz);
            const float rx = b.restX[k], ry = b.restY[k], rz = b.restZ[k];
            const float gr = gx * rx + gy * ry + gz * rz;
            const float bx = gx - gr * rx, by = gy - gr * ry, bz = gz - gr * rz;
            const float b2 = bx * bx + by * by + bz * bz;
            float toward, unit;
            if constexpr (kDivider == Divider::Exact) {  // 2 roots, 2 divisions
                const float bNorm = std::sqrt(b2);
                const bool bends = bNorm > 1e-20f;
                toward = bends ? tangent / bNorm : 0.0f;
                unit = bends ? 1.0f / std::sqrt(1.0f + tangent * tangent) : 1.0f;
            } else if constexpr (kDivider == Divider::OneLess) {  // 2 roots, 1 division
                const float bNorm = std::sqrt(b2);
                const bool bends = bNorm > 1e-20f;
                const float inverse = 1.0f / (bNorm * std::sqrt(1.0f + tangent * tangent));
                toward = bends ? tangent * inverse : 0.0f;
                unit = bends ? bNorm * inverse : 1.0f;
            } else {  // multiplications in their place: the loop's cost without the divider
                const bool bends = b2 > 1e-40f;
                toward = bends ? tangent * b2 : 0.0f;
                unit = bends ? 1.0f + tangent * tangent : 1.0f;
            }
            b.targetX[k] = unit * (rx + toward * bx);
            b.targetY[k] = unit * (ry + toward * by);
            b.targetZ[k] = unit * (rz + toward * bz);
        }
    }
}

// A Source's term of eq. 2 at 128 points (8 nodes of a block, as the solver samples them), for 16
// sources: s = Phi / ((core + d^2) d).
constexpr int kPoints = 8 * kLanes, kSources = 16;
struct Points {
    alignas(64) float x[kPoints], y[kPoints], z[kPoints], vx[kPoints], vy[kPoints], vz[kPoints];
};
template <Divider kDivider>
__attribute__((noinline)) void sources(Points& p, const float* centreX, const float* phi) {
    for (int l = 0; l < kPoints; ++l) p.vx[l] = p.vy[l] = p.vz[l] = 0.0f;
    for (int j = 0; j < kSources; ++j) {
        const float cx = centreX[j], cy = 0.5f * centreX[j], cz = 0.1f, strength = phi[j];
        const float core = 0.004f;
        _Pragma("GCC ivdep") _Pragma("GCC unroll 1") for (int l = 0; l < kPoints; ++l) {
            const float dx = p.x[l] - cx, dy = p.y[l] - cy, dz = p.z[l] - cz;
            const float d2 = dx * dx + dy * dy + dz * dz;
            float scale;
            if constexpr (kDivider == Divider::None) {
                const float denominator = (core + d2) * d2;
                scale = denominator > 0.0f ? strength * denominator : 0.0f;
            } else {
                const float denominator = (core + d2) * std::sqrt(d2);
                scale = denominator > 0.0f ? strength / denominator : 0.0f;
            }
            p.vx[l] += scale * dx;
            p.vy[l] += scale * dy;
            p.vz[l] += scale * dz;
        }
    }
}

// The same terms in explicit AVX-512 (either build): 1 / ((core + d^2) d) = rsqrt(d^2 (core +
// d^2)^2) from the 14-bit estimate and one Newton step, no divider. Every point here is far from
// the normal floats' ends, so the exact fallback a solver would need is left out.
__attribute__((noinline)) void sourcesRsqrt14(Points& p, const float* centreX, const float* phi) {
    for (int l = 0; l < kPoints; ++l) p.vx[l] = p.vy[l] = p.vz[l] = 0.0f;
    const __m512 half = _mm512_set1_ps(0.5f), threeHalves = _mm512_set1_ps(1.5f);
    for (int j = 0; j < kSources; ++j) {
        const __m512 cx = _mm512_set1_ps(centreX[j]), cy = _mm512_set1_ps(0.5f * centreX[j]);
        const __m512 cz = _mm512_set1_ps(0.1f), strength = _mm512_set1_ps(phi[j]);
        const __m512 core = _mm512_set1_ps(0.004f);
        for (int l = 0; l < kPoints; l += 16) {
            const __m512 dx = _mm512_sub_ps(_mm512_load_ps(p.x + l), cx);
            const __m512 dy = _mm512_sub_ps(_mm512_load_ps(p.y + l), cy);
            const __m512 dz = _mm512_sub_ps(_mm512_load_ps(p.z + l), cz);
            const __m512 d2 =
                _mm512_fmadd_ps(dx, dx, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dz, dz)));
            const __m512 c = _mm512_add_ps(core, d2);
            const __m512 x = _mm512_mul_ps(_mm512_mul_ps(c, c), d2);
            // The masked form: GCC 12 warns about the unmasked one's undefined operand.
            const __m512 estimate = _mm512_maskz_rsqrt14_ps(0xFFFF, x);
            const __m512 newton = _mm512_fnmadd_ps(_mm512_mul_ps(_mm512_mul_ps(half, x), estimate),
                                                   estimate, threeHalves);
            const __m512 scale = _mm512_mul_ps(_mm512_mul_ps(strength, estimate), newton);
            _mm512_store_ps(p.vx + l, _mm512_fmadd_ps(scale, dx, _mm512_load_ps(p.vx + l)));
            _mm512_store_ps(p.vy + l, _mm512_fmadd_ps(scale, dy, _mm512_load_ps(p.vy + l)));
            _mm512_store_ps(p.vz + l, _mm512_fmadd_ps(scale, dz, _mm512_load_ps(p.vz + l)));
        }
    }
}

// Best of 30 repetitions (the machine's speed drifts), in ns.
template <class Body>
double best(int calls, Body&& body) {
    double fastest = 1e30;
    for (int repetition = 0; repetition < 30; ++repetition) {
        const auto start = std::chrono::steady_clock::now();
        for (int c = 0; c < calls; ++c) body();
        fastest = std::min(fastest, std::chrono::duration<double, std::nano>(
                                        std::chrono::steady_clock::now() - start)
                                        .count());
    }
    return fastest;
}

Block block;
Points points;

template <Divider kDivider>
void probeTargets(const char* name) {
    unsigned clamps[kLanes] = {};
    const int calls = 20000;
    const double ns = best(calls, [&] {
        targets<kDivider>(block, clamps);
        block.acrossNorm[kLanes] += 1e-12f;  // a dependency on the last call's inputs
    });
    std::printf("targets loop, %-28s %6.2f ns per node of 16 lanes (clamps %u)\n", name,
                ns / (calls * (kNodes - 1)), clamps[0]);
}

template <auto kLoop>
void probeSources(const char* name) {
    float centreX[kSources], phi[kSources];
    for (int j = 0; j < kSources; ++j) {
        centreX[j] = 0.1f * static_cast<float>(j) - 0.5f;
        phi[j] = (j % 2 != 0) ? 0.002f : -0.002f;
    }
    const int calls = 5000;
    const double ns = best(calls, [&] {
        kLoop(points, centreX, phi);
        points.x[0] += 1e-9f;
    });
    std::printf("source terms, %-27s %6.2f ns per 16 points and source (v %g)\n", name,
                ns / (calls * (kPoints / 16.0) * kSources), static_cast<double>(points.vx[3]));
}

}  // namespace

int main() {
    for (int k = 0; k < kSlots; ++k) {
        const float t = 0.001f * static_cast<float>(k);
        block.acrossX[k] = 0.6f;
        block.acrossY[k] = 0.8f * std::cos(t);
        block.acrossZ[k] = 0.8f * std::sin(t);
        block.acrossNorm[k] = 0.01f * static_cast<float>(k % 7);
        block.frameW[k] = std::cos(t);
        block.frameX[k] = std::sin(t);
        block.frameY[k] = block.frameZ[k] = 0.0f;
        block.restX[k] = block.restY[k] = 0.0f;
        block.restZ[k] = 1.0f;
        block.compliance[k] = 300.0f;
    }
    for (int l = 0; l < kPoints; ++l) {
        points.x[l] = 0.01f * static_cast<float>(l);
        points.y[l] = 0.02f * static_cast<float>(l % 7);
        points.z[l] = 0.03f * static_cast<float>(l % 5);
    }
    probeTargets<Divider::Exact>("exact (4 roots/divisions)");
    probeTargets<Divider::OneLess>("3 roots/divisions");
    probeTargets<Divider::None>("no root or division");
    probeSources<sources<Divider::Exact>>("exact (a root, a division)");
    probeSources<sources<Divider::None>>("no root or division");
    probeSources<sourcesRsqrt14>("AVX-512 rsqrt14 + Newton");
}
