// cos(x) that the compiler can vectorise: Cody-Waite reduction by pi/2 in three parts and
// fdlibm's sine and cosine kernels on [-pi/4, pi/4], selected by the quadrant without branches.
// Within 1 ulp or so of libm's cos for |x| <= kCosineRange; beyond that the reduction loses bits
// and callers use std::cos (the waves' phases only get there after days of simulated time).
// A float version below serves the fast path, and tangentBelowQuarterTurn the beam law's joints.
#pragma once

#include <cmath>
#include <cstdint>

namespace anemone::detail {

inline constexpr double kCosineRange = 1.0e6;  // |q| < 2^20: q * (each part of pi/2) is exact
/// The float version's range: |q| < 2^13, so that q times the 8-bit first part of pi/2 is exact.
inline constexpr double kCosineRangeFloat = 8192.0;

/// sin r and cos r for |r| <= pi/4: fdlibm's kernels.
inline void sineAndCosineKernel(double r, double& sine, double& cosineOfR) {
    const double z = r * r;
    sine =
        r +
        r * z *
            (-1.66666666666666324348e-01 +
             z * (8.33333333332248946124e-03 +
                  z * (-1.98412698298579493134e-04 +
                       z * (2.75573137070700676789e-06 +
                            z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
    cosineOfR =
        1.0 - 0.5 * z +
        z * z *
            (4.16666666666666019037e-02 +
             z * (-1.38888888888741095749e-03 +
                  z * (2.48015872894767294178e-05 +
                       z * (-2.75573143513906633035e-07 +
                            z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
}

inline double cosine(double x) {
    const double q = std::floor(x * 0.636619772367581343076 + 0.5);  // nearest multiple of pi/2
    // pi/2 = p1 + p2 + p3, each of 33 bits (fdlibm's pio2_1, pio2_2, pio2_3).
    double r = x - q * 1.57079632673412561417e+00;
    r -= q * 6.07710050630396597660e-11;
    r -= q * 2.02226624871116645580e-21;
    double sine, cosineOfR;
    sineAndCosineKernel(r, sine, cosineOfR);
    // cos(r + q pi/2) for q mod 4 = 0, 1, 2, 3: cos r, -sin r, -cos r, sin r.
    const auto quadrant = static_cast<std::int64_t>(q);
    const double value = (quadrant & 1) ? sine : cosineOfR;
    return ((quadrant + 1) & 2) ? -value : value;
}

/// The same in float for the fast path (decision 0007): Cephes' reduction by pi/2 in three parts
/// and its single-precision kernels; within 2 ulp of the exact cosine for |x| <= 8192 (a test).
/// sin r and cos r for |r| <= pi/4: Cephes' single-precision kernels.
inline void sineAndCosineKernel(float r, float& sine, float& cosineOfR) {
    const float z = r * r;
    sine = r + r * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * -1.9515295891e-4f));
    cosineOfR =
        1.0f - 0.5f * z +
        z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
}

inline float cosine(float x) {
    const float q = std::floor(x * 0.636619772f + 0.5f);
    float r = x - q * 1.5703125f;
    r -= q * 4.837512969970703125e-4f;
    r -= q * 7.54978995489188216e-8f;
    float sine, cosineOfR;
    sineAndCosineKernel(r, sine, cosineOfR);
    const auto quadrant = static_cast<std::int32_t>(q);
    const float value = (quadrant & 1) ? sine : cosineOfR;
    return ((quadrant + 1) & 2) ? -value : value;
}

/// tan(a) for 0 <= a < pi/2, vectorisable: the kernels on a, or on pi/2 - a past pi/4, where
/// tan a = cos(pi/2 - a) / sin(pi/2 - a). Within a few ulp for a up to 1.5698 (the beam law's
/// largest joint turn); the subtraction loses only bits that 1.5698 keeps.
template <class Real>
inline Real tangentBelowQuarterTurn(Real a) {
    constexpr Real kQuarterTurn = Real(1.57079632679489661923);
    const bool upper = a > Real(0.5) * kQuarterTurn;
    const Real r = upper ? kQuarterTurn - a : a;
    Real sine, cosineOfR;
    sineAndCosineKernel(r, sine, cosineOfR);
    return upper ? cosineOfR / sine : sine / cosineOfR;
}

}  // namespace anemone::detail
