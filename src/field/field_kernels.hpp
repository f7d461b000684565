// The field equations as branch-free scalar kernels, shared by the public one-point functions
// and the lane loops of the solver, so each equation is written exactly once.
#pragma once

#include <anemone/field.hpp>

#include <cmath>

#include "../core/cosine.hpp"
#include "../core/vectorize.hpp"

namespace anemone::detail {

/// eq. 2 written as V = s * Cp: s = Phi / ((|Phi|/Phi_max + d^2) d), with core = |Phi|/Phi_max
/// (SPEC 3.8). Zero at the centre, where the direction is undefined (SPEC 3.9).
inline double radialScale(double d2, double phi, double core) {
    const double denominator = (core + d2) * std::sqrt(d2);
    return denominator > 0.0 ? phi / denominator : 0.0;
}

/// eq. 4 written as V = s * (Cp x R): the magnitude uses d = |Cp| (SPEC 3.10), the direction
/// |Cp x R|. Zero on the axis.
inline double whirlScale(double d2, double crossNorm2, double phi, double core) {
    const double denominator = (core + d2) * std::sqrt(crossNorm2);
    return denominator > 0.0 ? phi / denominator : 0.0;
}

/// eq. 5's intensity Phi(p, t) without the waves: the altitude factor max(0, 1 + g (z - z0)).
inline double altitudeFactor(double z, double reference, double gain) {
    const double f = 1.0 + gain * (z - reference);
    return f > 0.0 ? f : 0.0;
}

/// The culling window (SPEC 3.19): 1 within half the reach, 0 at and beyond it, a smoothstep in
/// d^2 between, so that nothing pops as a singularity's reach crosses a node.
inline double cullWindow(double d2, double reach2) {
    double t = (d2 - 0.25 * reach2) / (0.75 * reach2);
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return 1.0 - t * t * (3.0 - 2.0 * t);
}

/// V at `lanes` points (SoA), eq. 1: the sum over every singularity of the snapshot. The loops
/// run over singularities outside and points inside so that the inner loop vectorises.
template <int kLanes>
inline void sampleLanes(const FieldSnapshot& s, const double* __restrict px,
                        const double* __restrict py, const double* __restrict pz,
                        double* __restrict vx, double* __restrict vy, double* __restrict vz) {
    ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) vx[l] = vy[l] = vz[l] = 0.0;
    const std::size_t nRadial = s.radialX.size();
    const bool windowed = !s.radialReach2.empty() || !s.whirlReach2.empty();
    for (std::size_t j = 0; j < nRadial; ++j) {
        const double cx = s.radialX[j], cy = s.radialY[j], cz = s.radialZ[j];
        const double phi = s.radialPhi[j], core = s.radialCore[j];
        if (windowed) {
            const double reach2 = s.radialReach2[j];
            ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
                const double dx = px[l] - cx, dy = py[l] - cy, dz = pz[l] - cz;
                const double d2 = dx * dx + dy * dy + dz * dz;
                const double scale = radialScale(d2, phi, core) * cullWindow(d2, reach2);
                vx[l] += scale * dx;
                vy[l] += scale * dy;
                vz[l] += scale * dz;
            }
            continue;
        }
        ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
            const double dx = px[l] - cx, dy = py[l] - cy, dz = pz[l] - cz;
            const double scale = radialScale(dx * dx + dy * dy + dz * dz, phi, core);
            vx[l] += scale * dx;
            vy[l] += scale * dy;
            vz[l] += scale * dz;
        }
    }
    const std::size_t nWhirl = s.whirlX.size();
    for (std::size_t j = 0; j < nWhirl; ++j) {
        const double cx = s.whirlX[j], cy = s.whirlY[j], cz = s.whirlZ[j];
        const double rx = s.whirlAxisX[j], ry = s.whirlAxisY[j], rz = s.whirlAxisZ[j];
        const double phi = s.whirlPhi[j], core = s.whirlCore[j];
        const double reach2 = windowed ? s.whirlReach2[j] : 0.0;
        ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
            const double dx = px[l] - cx, dy = py[l] - cy, dz = pz[l] - cz;
            // Cp x R
            const double wx = dy * rz - dz * ry, wy = dz * rx - dx * rz, wz = dx * ry - dy * rx;
            const double d2 = dx * dx + dy * dy + dz * dz;
            double scale = whirlScale(d2, wx * wx + wy * wy + wz * wz, phi, core);
            if (windowed) scale *= cullWindow(d2, reach2);
            vx[l] += scale * wx;
            vy[l] += scale * wy;
            vz[l] += scale * wz;
        }
    }
    for (const FieldSnapshot::Directional& d : s.directional) {
        double intensity[kLanes];
        ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) intensity[l] = d.phi;
        for (std::size_t w = d.firstWave; w < d.firstWave + d.waveCount; ++w) {
            const FieldSnapshot::FlatWave& wave = s.waves[w];
            double arg[kLanes];
            const double kx = wave.wavevector.x, ky = wave.wavevector.y, kz = wave.wavevector.z;
            const double shift = wave.phase - wave.angularFrequency * s.time;
            // A count, not a flag: an integer sum reduction vectorises, a boolean one does not.
            int far = 0;
            ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
                arg[l] = kx * px[l] + ky * py[l] + kz * pz[l] + shift;
                far += std::abs(arg[l]) <= kCosineRange ? 0 : 1;
            }
            if (far != 0) {  // phases past the fast reduction's range (or not finite): libm
                for (int l = 0; l < kLanes; ++l) intensity[l] += wave.amplitude * std::cos(arg[l]);
                continue;
            }
            ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
                intensity[l] += wave.amplitude * cosine(arg[l]);
            }
        }
        ANEMONE_INDEPENDENT_ITERATIONS for (int l = 0; l < kLanes; ++l) {
            const double i =
                intensity[l] * altitudeFactor(pz[l], d.altitudeReference, d.altitudeGain);
            vx[l] += i * d.direction.x;
            vy[l] += i * d.direction.y;
            vz[l] += i * d.direction.z;
        }
    }
}

}  // namespace anemone::detail
