// Seeded random numbers that are the same on every platform: std::mt19937_64 is specified
// exactly, the standard distributions are not, so the mapping to [0, 1) is ours.
#pragma once

#include <cstdint>
#include <random>

namespace anemone::detail {

class Random {
public:
    explicit Random(std::uint64_t seed) : engine_(seed) {}
    /// Uniform in [0, 1).
    double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    /// Uniform in [a, b).
    double uniform(double a, double b) { return a + (b - a) * unit(); }

private:
    std::mt19937_64 engine_;
};

}  // namespace anemone::detail
