// Running the `anemone` program from tests: its exit code and output, paths of shipped scenes and
// a scratch folder per test process.
#pragma once

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace anemone {
namespace {

const std::filesystem::path kSource = ANEMONE_SOURCE_DIR;

struct CliRun {
    int exitCode = -1;
    std::string output;  // stdout and stderr together
};

inline CliRun run(const std::string& arguments, const std::string& input = "") {
    std::string command = fmt::format("'{}' {} 2>&1", ANEMONE_CLI, arguments);
    std::filesystem::path inputFile;
    if (!input.empty()) {
        inputFile =
            std::filesystem::temp_directory_path() / fmt::format("anemone-cli-in-{}", ::getpid());
        std::ofstream(inputFile) << input;
        command = fmt::format("'{}' {} < '{}' 2>&1", ANEMONE_CLI, arguments, inputFile.string());
    }
    CliRun result;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) return result;
    std::array<char, 4096> buffer{};
    std::size_t n = 0;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
        result.output.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (!inputFile.empty()) std::filesystem::remove(inputFile);
    return result;
}

inline std::string scene(const char* name) {
    return fmt::format("'{}'", (kSource / "scenes" / name).string());
}
inline std::string bad(const char* name) {
    return fmt::format("'{}'", (kSource / "tests/data/bad" / name).string());
}

inline std::filesystem::path scratch(const char* name) {
    const auto dir =
        std::filesystem::temp_directory_path() / fmt::format("anemone-cli-{}", ::getpid());
    std::filesystem::create_directories(dir);
    return dir / name;
}

}  // namespace
}  // namespace anemone
