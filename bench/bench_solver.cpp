// Google Benchmark: solver steps on the shared scene builders. Items are node-steps, so
// items_per_second is node-steps per second.
//   build/release/bench/anemone_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <anemone/builders.hpp>

#include <benchmark/benchmark.h>

namespace {

void paperScene(benchmark::State& state) {
    anemone::WorldDesc desc = anemone::builders::paperBenchmark();
    desc.settings.solver.threads = static_cast<int>(state.range(0));
    anemone::World world(desc);
    for (int i = 0; i < 5; ++i) world.step();
    for (auto _ : state) {
        world.step();
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(world.totalNodeCount()));
    state.counters["nodes"] = static_cast<double>(world.totalNodeCount());
}
BENCHMARK(paperScene)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()->Unit(benchmark::kMicrosecond);

void fieldSnapshot(benchmark::State& state) {
    const anemone::WorldDesc desc = anemone::builders::paperBenchmark();
    anemone::FieldSnapshot snapshot;
    double t = 0.0;
    for (auto _ : state) {
        desc.field.snapshot(t += 0.05, snapshot);
        benchmark::DoNotOptimize(snapshot.radialX.data());
    }
}
BENCHMARK(fieldSnapshot);

}  // namespace

BENCHMARK_MAIN();
