// Running the `anemone` program from tests: its exit code and output, paths of shipped scenes and
// a scratch folder per test process.
#pragma once

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

extern char** environ;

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

/// The program run with exactly these arguments, no shell between (so that a test can give it
/// names a shell would interpret); stdout and stderr together.
inline CliRun runArgv(std::vector<std::string> args) {
    args.insert(args.begin(), ANEMONE_CLI);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2];
    CliRun result;
    if (::pipe(fds) != 0) return result;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    pid_t child = 0;
    const int spawned = ::posix_spawn(&child, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    std::array<char, 4096> buffer{};
    for (ssize_t n = 0; (n = ::read(fds[0], buffer.data(), buffer.size())) > 0;)
        result.output.append(buffer.data(), std::size_t(n));
    ::close(fds[0]);
    int status = 0;
    if (spawned == 0) ::waitpid(child, &status, 0);
    result.exitCode = spawned == 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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

/// For the output tests: a fresh folder, a file's bytes, the names in a folder, and whether a
/// temporary is among them.
/// A shipped scene's path, unquoted (scene() quotes it for a shell).
inline std::string scenePath(const char* name) {
    return (kSource / "scenes" / name).string();
}

inline std::filesystem::path freshFolder(const char* name) {
    const std::filesystem::path dir = scratch(name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::set<std::string> namesIn(const std::filesystem::path& dir) {
    std::set<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        names.insert(entry.path().filename());
    return names;
}

inline bool anyTemporaryIn(const std::filesystem::path& dir) {
    for (const std::string& name : namesIn(dir))
        if (name.find(".tmp-") != std::string::npos) return true;
    return false;
}

}  // namespace
}  // namespace anemone
