#include "common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iostream>

namespace anemone::cli {

int& exitCode() {
    static int code = kExitOk;
    return code;
}

namespace {

/// "512M", "8G", "1.5G", "100000000": bytes.
std::optional<std::uint64_t> parseBytes(const std::string& text) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    double scale = 1.0;
    if (end && *end) {
        const char unit = static_cast<char>(std::toupper(static_cast<unsigned char>(*end)));
        scale = unit == 'K'   ? 0x1p10
                : unit == 'M' ? 0x1p20
                : unit == 'G' ? 0x1p30
                : unit == 'T' ? 0x1p40
                              : 0.0;
        ++end;
        if (*end == 'B' || *end == 'b') ++end;
    }
    const double bytes = value * scale;
    if (end == text.c_str() || *end || !std::isfinite(bytes) || !(bytes >= 1 << 20) ||
        bytes > 0x1p60)
        return std::nullopt;
    return static_cast<std::uint64_t>(bytes);
}

}  // namespace

void addSceneFlags(CLI::App& command, SceneFlags& flags) {
    command.add_flag("--allow-unknown-keys", flags.allowUnknownKeys,
                     "Report unknown keys as warnings only, instead of failing");
    command.add_flag("--allow-outside-files", flags.load.allowOutsideFiles,
                     "Let [[import]] files, and a glTF's buffers, lie outside the folder of the "
                     "file that names them");
    command
        .add_option_function<std::string>(
            "--max-memory",
            [&flags](const std::string& text) { flags.load.memoryBudget = *parseBytes(text); },
            fmt::format("Refuse scenes estimated to need more memory than this (e.g. 2G, 512M; "
                        "default half of this machine's, {} MiB)",
                        defaultMemoryBudget() >> 20))
        ->check([](const std::string& text) -> std::string {
            return parseBytes(text) ? "" : "expected a size of at least 1M, e.g. 512M or 8G";
        });
}

CLI::Validator numberIn(double min, double max) {
    return CLI::Validator(
        [min, max](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end || !std::isfinite(v))
                return fmt::format("expected a finite number, got '{}'", text);
            if (v < min || v > max)
                return fmt::format("{} is out of range; expected {:g} to {:g}", text, min, max);
            return "";
        },
        fmt::format("NUMBER in [{:g} - {:g}]", min, max));
}

void warnIfLong(const std::string& scene, const WorldDesc& world, double steps, double extraUpdates,
                const char* extra) {
    const double stepping = steps * estimateCost(world).nodeUpdatesPerStep;
    const double hours = (stepping + extraUpdates) / kNodeUpdatesPerSecond / 3600.0;
    if (!(hours >= 1.0)) return;
    const std::string work =
        steps > 0
            ? fmt::format(
                  "{:.3g} steps are {:.3g} node updates{}", steps, stepping,
                  extraUpdates > 0 ? fmt::format(", and {} {:.3g} more", extra, extraUpdates) : "")
            : fmt::format("{} are {:.3g} node updates", extra, extraUpdates);
    std::cerr << fmt::format(
        "{}: warning: {}: about {:.3g} hours or more; a larger time_step, fewer substeps{}, or a "
        "shorter run is faster\n",
        scene, work, hours, extraUpdates > 0 ? fmt::format(", fewer {}", extra) : "");
}

bool fitsMemoryBudget(const std::string& scene, const SceneFlags& flags, const SceneCost& cost,
                      std::uint64_t extraBytes, const char* what) {
    const std::uint64_t budget =
        flags.load.memoryBudget > 0 ? flags.load.memoryBudget : defaultMemoryBudget();
    const std::uint64_t needed = cost.memoryBytes + extraBytes;
    if (needed <= budget) return true;
    std::cerr << fmt::format(
        "{}: error: {} needs about {} MiB ({} fibers, {} nodes, {} skin vertices), "
        "more than the memory budget of {} MiB; make the scene smaller or raise --max-memory\n",
        scene, what, mebibytes(needed), cost.fibers, cost.nodes, cost.skinVertices,
        mebibytes(budget));
    return false;
}

std::optional<Scene> loadSceneOrReport(const std::string& path, const SceneFlags& flags) {
    const bool allowUnknownKeys = flags.allowUnknownKeys;
    SceneLoadResult result = loadSceneFile(path, flags.load);
    for (const Diagnostic& d : result.diagnostics) std::cerr << d.format() << '\n';
    if (result.hasErrors()) {
        exitCode() = kExitBadInput;
        return std::nullopt;
    }
    if (result.hasUnknownKeys() && !allowUnknownKeys) {
        std::cerr << fmt::format(
            "{}: error: unknown keys (see the warnings above); fix them or pass "
            "--allow-unknown-keys to ignore them\n",
            path);
        exitCode() = kExitBadInput;
        return std::nullopt;
    }
    return std::move(result.scene);
}

void showProgress(const char* what, long long done, long long total, double elapsedSeconds,
                  const char* unit) {
    if (!::isatty(STDERR_FILENO)) return;
    constexpr long long kWidth = 30;
    const long long filled = total > 0 ? done * kWidth / total : kWidth;
    const double eta = done > 0 ? elapsedSeconds / double(done) * double(total - done) : 0.0;
    std::cerr << fmt::format("\r{} [{:<{}}] {:3d}% {}/{} {}, ETA {:.1f} s ", what,
                             std::string(std::size_t(filled), '#'), kWidth,
                             total > 0 ? done * 100 / total : 100, done, total, unit, eta);
    if (done == total) std::cerr << '\n';
}

}  // namespace anemone::cli
