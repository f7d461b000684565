// anemone bench [SCENE]: node-steps per second of the solver.
#include <anemone/builders.hpp>

#include <fmt/format.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "common.hpp"

namespace anemone::cli {
namespace {

// Resident memory now (Linux /proc/self/statm), bytes.
double residentBytes() {
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (f == nullptr) return 0.0;
    long pages = 0, resident = 0;
    const int read = std::fscanf(f, "%ld %ld", &pages, &resident);
    std::fclose(f);
    return read == 2 ? double(resident) * double(::sysconf(_SC_PAGESIZE)) : 0.0;
}

}  // namespace

void addBenchCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "bench",
        "Measure solver speed in node-steps per second (median, min, max over repetitions). "
        "Default scene: the paper's 14,760 nodes (36 x 41 fibers of 10 nodes) under a "
        "current and two fish carrying a Source and a Hole");
    struct Options {
        std::string scene;
        int repetitions = 5, threads = 0;
        double seconds = 0.5;
        std::optional<SolverMode> mode;
        std::optional<BendingLaw> bending;
        std::optional<Precision> precision;
        std::optional<InstructionSet> instructionSet;
        SceneFlags sceneFlags;
        int meadow = 0, fish = 16, nodes = 10;
        double cull = -1.0;
    };
    auto options = std::make_shared<Options>();
    cmd->add_option("scene", options->scene,
                    "Scene file (.toml); default: the built-in paper scene");
    cmd->add_option("--repetitions,-r", options->repetitions, "Timed repetitions")
        ->check(numberIn(1, 1000))
        ->capture_default_str();
    cmd->add_option("--seconds", options->seconds, "Target duration of one repetition, s")
        ->check(numberIn(0.001, 600.0))
        ->capture_default_str();
    addThreadsOption(*cmd, options->threads);
    addEnumOption(*cmd, "--mode", options->mode, "Solver mode, overriding the scene's");
    addEnumOption(*cmd, "--bending", options->bending, "Bending law, overriding the scene's");
    auto* meadow =
        cmd->add_option("--meadow", options->meadow,
                        "Instead of a scene: a meadow of this many blades (100000 = 1M nodes) "
                        "under a current and --fish fish (builders::meadowBenchmark)")
            ->check(numberIn(double(builders::MeadowBenchmark::kBladesRange.min),
                             double(builders::MeadowBenchmark::kBladesRange.max)));
    cmd->add_option("--fish", options->fish, "With --meadow: fish, each carrying a singularity")
        ->check(numberIn(double(builders::MeadowBenchmark::kFishRange.min),
                         double(builders::MeadowBenchmark::kFishRange.max)))
        ->needs(meadow);
    cmd->add_option("--nodes", options->nodes, "With --meadow: nodes per blade")
        ->check(numberIn(double(builders::MeadowBenchmark::kNodeCountRange.min),
                         double(builders::MeadowBenchmark::kNodeCountRange.max)))
        ->needs(meadow);
    cmd->add_option("--cull", options->cull,
                    "Culling cut-off speed, m/s (0 = off), overriding the scene's cull_speed")
        ->check(numberIn(0.0, 1e6));
    addEnumOption(*cmd, "--precision", options->precision,
                  "Solver arithmetic, overriding the scene's: double (the reference) or single "
                  "(the fast path)");
    addInstructionSetOption(*cmd, options->instructionSet);
    addSceneFlags(*cmd, options->sceneFlags);
    cmd->callback([options] {
        WorldDesc desc;
        std::string name = "built-in paper scene";
        if (options->meadow > 0) {
            // Refused before it is built when it cannot fit (10^7 blades of 1,000 nodes would).
            SceneCost cost;
            cost.fibers = std::size_t(options->meadow);
            cost.nodes = cost.fibers * std::size_t(options->nodes);
            cost.memoryBytes = estimateMemory(cost.fibers, cost.nodes,
                                              options->precision.value_or(Precision::Double));
            if (!fitsMemoryBudget("--meadow", options->sceneFlags, cost, 0, "this meadow")) {
                exitCode() = kExitBadInput;
                return;
            }
            desc = builders::meadowBenchmark({options->meadow, options->nodes, options->fish, 1});
            name = fmt::format("meadow of {} blades, {} fish", options->meadow, options->fish);
        } else if (!options->scene.empty()) {
            auto scene = loadSceneOrReport(options->scene, options->sceneFlags);
            if (!scene) return;  // reported, exit code 2
            desc = std::move(scene->world);
            name = options->scene;
        } else {
            desc = builders::paperBenchmark();
        }
        desc.settings.solver.threads = options->threads;
        SolverSettings& solver = desc.settings.solver;
        solver.mode = options->mode.value_or(solver.mode);
        solver.bending = options->bending.value_or(solver.bending);
        if (options->cull >= 0.0) solver.cullSpeed = options->cull;
        solver.precision = options->precision.value_or(solver.precision);
        solver.instructionSet = options->instructionSet.value_or(solver.instructionSet);
        const bool single = desc.settings.solver.precision == Precision::Single;
        const double residentBefore = residentBytes();
        World world(desc);
        const double dt = world.settings().solver.timeStep;
        world.step(dt);
        const double worldBytes = residentBytes() - residentBefore;
        using Clock = std::chrono::steady_clock;
        // Warm up, and size a repetition to about --seconds.
        auto start = Clock::now();
        int calibrationSteps = 0;
        while (std::chrono::duration<double>(Clock::now() - start).count() < 0.1 ||
               calibrationSteps < 3) {
            world.step(dt);
            ++calibrationSteps;
        }
        const double perStep =
            std::chrono::duration<double>(Clock::now() - start).count() / calibrationSteps;
        const int steps = std::max(1, static_cast<int>(options->seconds / perStep));
        std::vector<double> rates;
        for (int r = 0; r < options->repetitions; ++r) {
            start = Clock::now();
            for (int s = 0; s < steps; ++s) world.step(dt);
            const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
            rates.push_back(double(steps) * double(world.totalNodeCount()) / seconds);
        }
        std::sort(rates.begin(), rates.end());
        const double median = rates.size() % 2
                                  ? rates[rates.size() / 2]
                                  : 0.5 * (rates[rates.size() / 2 - 1] + rates[rates.size() / 2]);
        const int threads = options->threads > 0
                                ? options->threads
                                : static_cast<int>(std::thread::hardware_concurrency());
        fmt::print(
            "{:.4g} node-steps/s (median of {}; min {:.4g}, max {:.4g}; {} threads; {} mode, {}; "
            "{}: "
            "{} nodes, "
            "{} singularities, {} steps per repetition)\n",
            median, rates.size(), rates.front(), rates.back(), threads, nameOf(solver.mode),
            single ? "single precision" : "double precision", name, world.totalNodeCount(),
            world.field().singularities.size(), steps);
        fmt::print("kernels: {} (this processor's best: {}; the build's own flags give: {})\n",
                   nameOf(world.instructionSet()), nameOf(bestInstructionSet()),
                   nameOf(compiledInstructionSet()));
        rusage usage{};
        ::getrusage(RUSAGE_SELF, &usage);
        fmt::print(
            "memory: the world takes {:.1f} MiB resident, {:.0f} bytes per node; peak resident "
            "{:.1f} MiB (with the scene description); culling {}\n",
            worldBytes / 1048576.0, worldBytes / double(world.totalNodeCount()),
            double(usage.ru_maxrss) / 1024.0,
            desc.settings.solver.cullSpeed > 0.0
                ? fmt::format("at {:g} m/s", desc.settings.solver.cullSpeed)
                : std::string("off"));
    });
}

}  // namespace anemone::cli
