// anemone simulate SCENE --out FILE: run a scene and write node positions (CSV or binary; the
// binary layout is in docs/simulate-format.md).
#include <anemone/simulation_file.hpp>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>

#include "common.hpp"
#include "outputs.hpp"

namespace anemone::cli {

void addSimulateCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand("simulate",
                                   "Run a scene and write node positions: CSV "
                                   "(step,time,fiber,node,x,y,z) when --out ends in .csv, "
                                   "the compact binary of docs/simulate-format.md otherwise");
    struct Options {
        std::string scene, out;
        long long steps = -1;
        double duration = -1.0, dt = 0.0;
        int threads = 0;
        long long every = 1;
        std::optional<SolverMode> mode;
        std::optional<BendingLaw> bending;
        std::optional<InstructionSet> instructionSet;
        bool strict = false;
        SceneFlags sceneFlags;
    };
    auto options = std::make_shared<Options>();
    cmd->add_option("scene", options->scene, "Scene file (.toml)")->required();
    auto* steps = cmd->add_option("--steps,-n", options->steps, "Number of solver steps")
                      ->check(numberIn(0LL, 1LL << 40));
    cmd->add_option("--duration,-d", options->duration,
                    "Simulated time, s (default: the scene's duration)")
        ->check(numberIn(0.0, 1e9))
        ->excludes(steps);
    cmd->add_option("--dt", options->dt, "Solver time step, s (default: the scene's, 0.05)")
        ->check(numberIn(SolverSettings::kTimeStepRange.min, SolverSettings::kTimeStepRange.max));
    addThreadsOption(*cmd, options->threads);
    cmd->add_option("--every", options->every,
                    "Write every K-th step (the first and the last always)")
        ->check(numberIn(1LL, 1LL << 40));
    cmd->add_option("--out,-o", options->out, "Output file: .csv, or anything else for binary")
        ->required();
    addEnumOption(*cmd, "--mode", options->mode, "Solver mode, overriding the scene's");
    addEnumOption(*cmd, "--bending", options->bending, "Bending law, overriding the scene's");
    addInstructionSetOption(*cmd, options->instructionSet);
    cmd->add_flag(
        "--strict", options->strict,
        "Exit with code 3 if any step reported trouble (a clamp, a guarded NaN, a break); "
        "the output is still written");
    addSceneFlags(*cmd, options->sceneFlags);
    cmd->callback([options] {
        auto scene = loadSceneOrReport(options->scene, options->sceneFlags);
        if (!scene) return;  // reported, exit code 2
        if (options->dt > 0.0) scene->world.settings.solver.timeStep = options->dt;
        SolverSettings& solver = scene->world.settings.solver;
        solver.mode = options->mode.value_or(solver.mode);
        solver.bending = options->bending.value_or(solver.bending);
        solver.instructionSet = options->instructionSet.value_or(solver.instructionSet);
        scene->world.settings.solver.threads = options->threads;
        const double dt = scene->world.settings.solver.timeStep;
        const double duration = options->duration >= 0.0 ? options->duration : scene->duration;
        const auto stepCount = static_cast<std::uint64_t>(
            options->steps >= 0 ? options->steps : std::llround(duration / dt));

        const auto every = static_cast<std::uint64_t>(options->every);
        const std::uint64_t frameTotal = stepCount / every + 1 + (stepCount % every != 0);
        if (frameTotal > std::numeric_limits<std::uint32_t>::max()) {
            std::cerr << fmt::format(
                "{}: error: {} steps would write {} frames, more than the output's 2^32 - 1; "
                "pass a larger --every or fewer --steps\n",
                options->out, stepCount, frameTotal);
            exitCode() = kExitBadInput;
            return;
        }
        RunOutputs outputs(scene->sources);
        std::string error;
        const auto staged = outputs.file(options->out, error);
        if (!staged) {
            std::cerr << fmt::format("{}: error: {}\n", options->out, error);
            exitCode() = kExitBadInput;
            return;
        }
        World world(scene->world);
        std::vector<int> nodeCounts;
        for (FiberId f = 0; f < world.fiberCount(); ++f) nodeCounts.push_back(world.nodeCount(f));
        const auto frames = static_cast<std::uint32_t>(frameTotal);
        // Written straight into the temporary RunOutputs staged; it commits it.
        SimulationFileWriter writer(*staged, SimulationFileWriter::formatFor(options->out),
                                    std::move(nodeCounts), frames, dt, OutputFile::Staging::Direct);
        if (!writer.ok()) {
            std::cerr << fmt::format("{}: error: cannot create the output file: {}\n", options->out,
                                     writer.error());
            exitCode() = kExitBadInput;
            return;
        }
        warnIfLong(options->scene, scene->world, double(stepCount));
        writer.frame(0, world);

        double worstLength = 0.0, worstRoot = 0.0, solverSeconds = 0.0;
        FiberId worstRootFiber = 0;
        std::uint64_t worstRootStep = 0, clamps = 0, guards = 0, unsettled = 0, troubledSteps = 0;
        std::vector<FiberBreak> breaks;
        const auto started = std::chrono::steady_clock::now();
        const auto secondsSince = [](std::chrono::steady_clock::time_point t) {
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        };
        double nextProgress = 0.0;
        for (std::uint64_t step = 1; step <= stepCount; ++step) {
            const auto start = std::chrono::steady_clock::now();
            const StepReport report = world.step(dt);
            solverSeconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            clamps += report.clampCount;
            guards += report.nanGuardCount;
            unsettled += report.unsettledCount;
            troubledSteps += report.ok() ? 0 : 1;
            breaks.insert(breaks.end(), report.breaks.begin(), report.breaks.end());
            worstLength = std::max(worstLength, world.maxSegmentLengthError());
            for (FiberId f = 0; f < world.fiberCount(); ++f) {
                const double force = glm::length(world.rootForce(f));
                if (force > worstRoot) {
                    worstRoot = force;
                    worstRootFiber = f;
                    worstRootStep = step;
                }
            }
            if (step % every == 0 || step == stepCount) writer.frame(step, world);
            // A bar (on a terminal) about twice a second, once the run has taken two seconds.
            const double elapsed = secondsSince(started);
            if (elapsed > 2.0 && (elapsed > nextProgress || step == stepCount)) {
                showProgress("simulate", static_cast<long long>(step),
                             static_cast<long long>(stepCount), elapsed, "steps");
                nextProgress = elapsed + 0.5;
            }
        }
        if (!writer.commit(error) || !outputs.commit(error)) {
            std::cerr << fmt::format("{}: error: cannot write the output: {}\n", options->out,
                                     error);
            // A failed write is the disk's or the folder's (full, read-only, gone), not a bug.
            exitCode() = kExitBadInput;
            return;
        }
        const double nodeSteps = double(stepCount) * double(world.totalNodeCount());
        fmt::print(
            messages(),
            "simulated {} steps of {:g} s ({:g} s), {} fibers, {} nodes: {:.3g} node-steps/s "
            "({} threads)\n",
            stepCount, dt, world.time(), world.fiberCount(), world.totalNodeCount(),
            solverSeconds > 0.0 ? nodeSteps / solverSeconds : 0.0,
            options->threads > 0 ? options->threads : int(std::thread::hardware_concurrency()));
        fmt::print(messages(),
                   "largest segment-length error {:.3g} (relative); largest root force {:.6g} N "
                   "(fiber {}, step {})\n",
                   worstLength, worstRoot, worstRootFiber, worstRootStep);
        fmt::print(messages(),
                   "step report: {} steps with flags; {} clamps, {} NaN guards, {} fiber-steps "
                   "unsettled (flipped), {} fibers broke\n",
                   troubledSteps, clamps, guards, unsettled, breaks.size());
        for (std::size_t k = 0; k < std::min<std::size_t>(breaks.size(), 20); ++k) {
            fmt::print(messages(), "  fiber {} broke at node {}, t = {:g} s\n", breaks[k].fiber,
                       breaks[k].node, breaks[k].time);
        }
        if (breaks.size() > 20) fmt::print(messages(), "  ... and {} more\n", breaks.size() - 20);
        fmt::print(messages(), "wrote {} ({} frames)\n", options->out, frames);
        if (options->strict && troubledSteps > 0) {
            std::cerr << fmt::format("{}: error: --strict: {} steps reported trouble\n",
                                     options->scene, troubledSteps);
            exitCode() = kExitNumericalTrouble;
        }
    });
}

}  // namespace anemone::cli
