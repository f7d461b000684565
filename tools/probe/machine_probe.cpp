// What one core of the machine can do, for reading the solver's timings (docs/performance.md,
// "Where this core's limits are"): FMA throughput at 256 and 512 bits, square root and division
// throughput, and the cost of a TBB fork and join over the paper scene's 93 blocks. Not part of
// the build (it needs AVX-512); by hand, then on both cores at once (the fork and join needs both
// cores: pinned to one, TBB runs it on one thread):
//   g++ -O2 -march=native -o /tmp/anemone-probe tools/probe/machine_probe.cpp -ltbb
//   /tmp/anemone-probe
//   (taskset -c 0 /tmp/anemone-probe > /tmp/probe0.txt &); taskset -c 1 /tmp/anemone-probe
#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>

namespace {

volatile double probeSink;  // keeps the fork-and-join work from being optimised away

double seconds(auto&& body) {
    const auto start = std::chrono::steady_clock::now();
    body();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// 12 independent chains in 12 registers: enough to cover the FMA latency on two ports. The asm
// keeps each instruction as written.
#define ANEMONE_PROBE_FMA(c, a) asm volatile("vfmadd213ps %1, %1, %0" : "+" c(a) : c(factor))
#define ANEMONE_PROBE_FMA12(c) \
    ANEMONE_PROBE_FMA(c, a0);  \
    ANEMONE_PROBE_FMA(c, a1);  \
    ANEMONE_PROBE_FMA(c, a2);  \
    ANEMONE_PROBE_FMA(c, a3);  \
    ANEMONE_PROBE_FMA(c, a4);  \
    ANEMONE_PROBE_FMA(c, a5);  \
    ANEMONE_PROBE_FMA(c, a6);  \
    ANEMONE_PROBE_FMA(c, a7);  \
    ANEMONE_PROBE_FMA(c, a8);  \
    ANEMONE_PROBE_FMA(c, a9);  \
    ANEMONE_PROBE_FMA(c, a10); \
    ANEMONE_PROBE_FMA(c, a11)

template <class Vector>
double fmaRate(Vector one, Vector factor) {
    const long n = 200'000'000;
    Vector a0 = one, a1 = one, a2 = one, a3 = one, a4 = one, a5 = one, a6 = one, a7 = one, a8 = one,
           a9 = one, a10 = one, a11 = one;
    const double t = seconds([&] {
        for (long i = 0; i < n; ++i) {
            if constexpr (sizeof(Vector) == 32) {
                ANEMONE_PROBE_FMA12("x");
            } else {
                ANEMONE_PROBE_FMA12("v");
            }
        }
    });
    return 12.0 * n / t;
}

void fmaThroughput() {
    std::printf("FMA, 256-bit: %.2f G instructions/s\n",
                fmaRate(_mm256_set1_ps(1.0f), _mm256_set1_ps(0.999f)) / 1e9);
    std::printf("FMA, 512-bit: %.2f G instructions/s\n",
                fmaRate(_mm512_set1_ps(1.0f), _mm512_set1_ps(0.999f)) / 1e9);
}

// 8 independent chains of (add, op): the divider's throughput, not its latency, is the bound.
// (__m256 and __m512 are GCC vector types: + adds lane by lane.)
template <class Vector, class Op>
void dividerThroughput(const char* name, Vector start, Vector offset, Op op) {
    const long n = 2'500'000;
    Vector v[8];
    for (auto& x : v) x = start;
    const double t = seconds([&] {
        for (long i = 0; i < n; ++i) {
            for (auto& x : v) x = op(x + offset);
        }
        asm volatile("" : : "m"(v));
    });
    std::printf("%s: %.2f ns per instruction\n", name, t / (8.0 * n) * 1e9);
}

void forkJoin() {
    auto work = [](long iterations) {
        double x = 1.0;
        for (long i = 0; i < iterations; ++i) x = x * 1.0000001 + 1e-9;
        probeSink = x;
    };
    const double perIteration = seconds([&] { work(10'000'000); }) / 1e7;
    constexpr int kBlocks = 93;  // the paper scene's blocks of 16 fibers
    const long perBlock = static_cast<long>(60e-6 / perIteration / kBlocks);  // 60 us a step
    tbb::task_arena arena(2);
    const int steps = 20'000;
    const double t = seconds([&] {
        for (int s = 0; s < steps; ++s) {
            arena.execute([&] {
                tbb::parallel_for(tbb::blocked_range<int>(0, kBlocks, 1),
                                  [&](const tbb::blocked_range<int>& r) {
                                      for (int b = r.begin(); b != r.end(); ++b) work(perBlock);
                                  });
            });
        }
    });
    std::printf(
        "fork and join, 60 us of work in 93 blocks on 2 threads: %.1f us a step (30 ideal)\n",
        t / steps * 1e6);
}

}  // namespace

int main() {
    fmaThroughput();
    const __m256 c8 = _mm256_set1_ps(1e-4f);
    dividerThroughput("sqrt, 256-bit", _mm256_set1_ps(2.0f), c8,
                      [](__m256 x) { return _mm256_sqrt_ps(x); });
    dividerThroughput("div, 256-bit", _mm256_set1_ps(2.0f), c8,
                      [c8](__m256 x) { return _mm256_div_ps(c8, x); });
    const __m512 c16 = _mm512_set1_ps(1e-4f);
    dividerThroughput("sqrt, 512-bit", _mm512_set1_ps(2.0f), c16,
                      [](__m512 x) { return _mm512_sqrt_ps(x); });
    dividerThroughput("div, 512-bit", _mm512_set1_ps(2.0f), c16,
                      [c16](__m512 x) { return _mm512_div_ps(c16, x); });
    forkJoin();
}
