// What the subcommands of the `anemone` program share.
#pragma once

#include <anemone/scene.hpp>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace anemone::cli {

/// Exit codes: 0 success, 1 internal failure, 2 bad input (scene, arguments, data), 3 numerical
/// trouble reported by a step under --strict.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNumericalTrouble = 3;

/// The exit code a subcommand's callback leaves for main() to return.
int& exitCode();

/// The options every command that reads a scene has: --allow-unknown-keys,
/// --allow-outside-files, --max-memory.
struct SceneFlags {
    bool allowUnknownKeys = false;
    SceneLoadOptions load;
};
void addSceneFlags(CLI::App& command, SceneFlags& flags);

/// The opening every subcommand that reads a scene shares: loads it, printing every diagnostic to
/// stderr; unknown keys fail unless allowed. On failure it has set the exit code to 2 (bad
/// input), and the command only returns.
[[nodiscard]] std::optional<Scene> loadSceneOrReport(const std::string& path,
                                                     const SceneFlags& flags);

/// A check for a number option: a finite number (not nan, not inf, all of the text) in
/// [min, max]. CLI11's own Range lets nan through, since every comparison with nan is false.
[[nodiscard]] CLI::Validator numberIn(double min, double max);

/// An option whose value is one of E's names (anemone/enum_names.hpp), stored into `target`
/// when given. The help lists the names.
template <class E>
CLI::Option* addEnumOption(CLI::App& command, const std::string& flags, std::optional<E>& target,
                           const std::string& help) {
    return command
        .add_option_function<std::string>(
            flags, [&target](const std::string& name) { target = parseName<E>(name); }, help)
        ->check(CLI::IsMember(enumNameStrings<E>()));
}

/// --isa: which build of the solver's kernels runs (bench and simulate).
/// --threads / -j: worker threads, in SolverSettings::kThreadsRange (0 = all cores).
inline CLI::Option* addThreadsOption(CLI::App& command, int& threads) {
    return command.add_option("--threads,-j", threads, "Worker threads (0 = all cores)")
        ->check(numberIn(double(SolverSettings::kThreadsRange.min),
                         double(SolverSettings::kThreadsRange.max)));
}

inline CLI::Option* addInstructionSetOption(CLI::App& command,
                                            std::optional<InstructionSet>& target) {
    return addEnumOption(command, "--isa", target,
                         "The solver kernels' instruction set (default best: the fastest this "
                         "processor runs; one it cannot run falls back to that). Every set gives "
                         "the same bits");
}

/// Bytes in MiB, rounded up, for messages.
[[nodiscard]] inline std::uint64_t mebibytes(std::uint64_t bytes) {
    return (bytes + (1u << 20) - 1) >> 20;
}

/// False, after a message naming the scene and --max-memory (exit 2), when `what` (e.g. "a
/// render of this scene") needs more than the budget: the run's memory plus `extraBytes`.
[[nodiscard]] bool fitsMemoryBudget(const std::string& scene, const SceneFlags& flags,
                                    const SceneCost& cost, std::uint64_t extraBytes,
                                    const char* what);

/// Warns on stderr when a run of `steps` steps of this scene, plus `extraUpdates` node updates of
/// other work (`extra`: "marine snow", "voxels"), will take an hour or more at
/// kNodeUpdatesPerSecond.
void warnIfLong(const std::string& scene, const WorldDesc& world, double steps,
                double extraUpdates = 0, const char* extra = "");

/// A progress bar with ETA on stderr, when it is a terminal: "WHAT [####  ] 42% 21/50 UNIT,
/// ETA 3.1 s"; the last call (done == total) ends the line.
void showProgress(const char* what, long long done, long long total, double elapsedSeconds,
                  const char* unit);

void addCheckCommand(CLI::App& app);
void addFieldCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
// With the renderer (ANEMONE_BUILD_RENDER):
void addRenderCommand(CLI::App& app);
void addViewCommand(CLI::App& app);
void addExportCommand(CLI::App& app);
// With OpenVDB (ANEMONE_BUILD_VDB):
void addExportFieldCommand(CLI::App& app);

}  // namespace anemone::cli
