// Scene builders shared by the CLI's bench, the Google Benchmark programs, tests and examples.
#pragma once

#include <anemone/world.hpp>

#include <cstdint>
#include <limits>
#include <string>

namespace anemone::builders {

/// A grid of nx x ny straight vertical fibers centred on `center`, all with the same profile.
struct FiberGrid {
    int countX = 10, countY = 10;
    double spacingX = 1.0, spacingY = 1.0;  ///< m
    Vec3 center{0, 0, 0};
    int nodeCount = 10;
    double segmentLength = 0.1;  ///< m
    std::vector<double> radii;   ///< one per node, m
    double stiffness = 1.0, exponent = 2.0;
    double density = 0.0;                        ///< kg/m^3, 0 = the fluid's
    double youngModulus = 1e6, thickness = 0.0;  ///< Pa, m: the beam law's (FiberDesc)
    double breakingForce = std::numeric_limits<double>::infinity();  ///< N
};
void addFiberGrid(WorldDesc& desc, const FiberGrid& grid);

/// The benchmark of the paper's performance scene: 36 x 41 straight fibers of 10 nodes
/// (14,760 nodes), a current with a wave, and two fish swimming loops over them, one carrying a
/// Source, one a Hole.
[[nodiscard]] WorldDesc paperBenchmark();

/// The performance issue's large scenes: a square meadow of `blades` seagrass blades of
/// `nodeCount` nodes, 3 cm apart, 20 cm tall, under a current with a wave, and `fish` fish
/// (each carrying a Hole or, every other one, a Source) swimming loops of their own over it at
/// 25 cm. 100,000 blades of 10 nodes is the million-node meadow.
struct MeadowBenchmark {
    int blades = 100000;
    int nodeCount = 10;
    int fish = 16;
    std::uint32_t seed = 1;
    /// What every host accepts (the CLI's bench --meadow, Python's meadow_benchmark).
    static constexpr CountRange kBladesRange{1, 10'000'000}, kNodeCountRange{2, 1000},
        kFishRange{0, 1'000'000};
};
/// Empty when `params` lies within the ranges above, else what is wrong (meadowBenchmark itself
/// clamps, for its own callers; hosts refuse instead).
[[nodiscard]] std::string validate(const MeadowBenchmark& params);
[[nodiscard]] WorldDesc meadowBenchmark(const MeadowBenchmark& params);

}  // namespace anemone::builders
