// Outputs nobody else can steer: temporaries made exclusively under random names and removed only
// when they are still what was made, links written through, outputs that collide with inputs or
// with each other under other spellings, every ending signal, memory limits (src/io/
// replace_file.hpp, apps/anemone/outputs.cpp; docs/robustness.md, "Outputs and signals"). The
// cases that render are in render_output_test.cpp.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "io/replace_file.hpp"

namespace anemone {
namespace {

namespace fs = std::filesystem;

TEST(Temporaries, AreMadeExclusivelyUnderRandomNamesAndNeverFollowALink) {
    const fs::path dir = freshFolder("exclusive");
    std::string error;
    const auto target = detail::resolveOutput(dir / "out.bin", error);
    ASSERT_TRUE(target) << error;
    const auto a = detail::createTemporary(*target, false, "", error);
    const auto b = detail::createTemporary(*target, false, "", error);
    ASSERT_TRUE(a && b) << error;
    EXPECT_NE(a->path, b->path);  // two writers of one target never share a temporary
    EXPECT_EQ(a->path.filename().string().rfind("out.bin.tmp-", 0), 0u) << a->path;
    EXPECT_NE(a->path.filename().string().find(std::to_string(::getpid())), 12u);
    struct stat info {};
    ASSERT_EQ(::lstat(a->path.c_str(), &info), 0);
    EXPECT_TRUE(S_ISREG(info.st_mode));
    detail::discardTemporary(*a);
    detail::discardTemporary(*b);
    EXPECT_TRUE(namesIn(dir).empty());
}

TEST(Temporaries, WhatSomeoneElsePutInTheirPlaceIsNeverRemoved) {
    const fs::path dir = freshFolder("swapped");
    std::string error;
    const auto target = detail::resolveOutput(dir / "frames", error);
    ASSERT_TRUE(target) << error;
    // A folder swapped for someone else's folder of data, a file for someone else's file.
    const auto folder = detail::createTemporary(*target, true, "", error);
    ASSERT_TRUE(folder) << error;
    // Moved away, not removed: a removed inode's number may be handed to the next file made.
    fs::rename(folder->path, dir / "ours-moved-away");
    fs::create_directory(folder->path);
    std::ofstream(folder->path / "precious") << "data";
    detail::discardTemporary(*folder);
    EXPECT_EQ(slurp(folder->path / "precious"), "data");
    const auto file = detail::createTemporary(*target, false, "", error);
    ASSERT_TRUE(file) << error;
    fs::rename(file->path, dir / "ours-too");
    std::ofstream(file->path) << "theirs";
    std::string why;
    EXPECT_FALSE(detail::replaceWith(*file, *target, why));
    EXPECT_NE(why.find("replaced by something else"), std::string::npos) << why;
    detail::discardTemporary(*file);
    EXPECT_EQ(slurp(file->path), "theirs");
    EXPECT_FALSE(fs::exists(dir / "frames"));
}

TEST(Temporaries, TheSignalHandlerRemovesThousandsAndOnlyTheirOwn) {
    const fs::path dir = freshFolder("thousands");
    std::string error;
    std::vector<detail::Temporary> made;
    for (int k = 0; k < 1000; ++k) {
        const auto target = detail::resolveOutput(dir / fmt::format("frame_{:05}.vdb", k), error);
        ASSERT_TRUE(target) << error;
        const auto t = detail::createTemporary(*target, false, "", error);
        ASSERT_TRUE(t) << error;
        made.push_back(*t);
    }
    fs::rename(made[7].path, dir.parent_path() / "thousands-7-moved-away");
    std::ofstream(made[7].path) << "not ours";
    detail::removeTemporariesFromSignalHandler();  // callable outside a handler too
    EXPECT_EQ(namesIn(dir), std::set<std::string>{made[7].path.filename()});
    for (const detail::Temporary& t : made) detail::discardTemporary(t);  // forgets them
    EXPECT_EQ(slurp(made[7].path), "not ours");
}

TEST(Temporaries, TheLongestLegalNameHasALegalTemporary) {
    const fs::path dir = freshFolder("long");
    const std::string name = std::string(251, 'n') + ".bin";  // 255 bytes, NAME_MAX
    const CliRun r = runArgv(
        {"simulate", scenePath("fig12-hole.toml"), "--steps", "2", "-o", (dir / name).string()});
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(namesIn(dir), std::set<std::string>{name});
}

TEST(Outputs, ALinkToAFileUpdatesTheFileAndStaysALink) {
    const fs::path dir = freshFolder("link");
    std::ofstream(dir / "victim.bin") << "old";
    fs::create_symlink("victim.bin", dir / "out.bin");
    const CliRun r = runArgv({"simulate", scenePath("fig12-hole.toml"), "--steps", "2", "-o",
                              (dir / "out.bin").string()});
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fs::is_symlink(dir / "out.bin"));
    EXPECT_EQ(slurp(dir / "victim.bin").substr(0, 7), "ANEMSIM");
    EXPECT_EQ(namesIn(dir), (std::set<std::string>{"out.bin", "victim.bin"}));
    // A link to nothing is refused, and creates nothing.
    fs::create_symlink("nowhere.bin", dir / "dangling.bin");
    const CliRun dangling = runArgv({"simulate", scenePath("fig12-hole.toml"), "--steps", "2", "-o",
                                     (dir / "dangling.bin").string()});
    EXPECT_EQ(dangling.exitCode, 2) << dangling.output;
    EXPECT_NE(dangling.output.find("which does not exist"), std::string::npos) << dangling.output;
    EXPECT_FALSE(fs::exists(dir / "nowhere.bin"));
}

TEST(Outputs, StdoutAsAnOutputGetsTheDataAndTheMessagesGoToStderr) {
    const fs::path dir = freshFolder("stdout");
    const fs::path data = dir / "data.bin", messages = dir / "messages.txt";
    for (const char* spelling : {"/dev/stdout", "/proc/self/fd/1", "/dev/fd/1"}) {
        const std::string command =
            fmt::format("'{}' simulate {} --steps 2 -o {} > '{}' 2> '{}'", ANEMONE_CLI,
                        scene("fig12-hole.toml"), spelling, data.string(), messages.string());
        ASSERT_EQ(std::system(command.c_str()), 0) << spelling << ": " << slurp(messages);
        const std::string bytes = slurp(data);
        EXPECT_EQ(bytes.substr(0, 7), "ANEMSIM") << spelling;
        EXPECT_EQ(bytes.find("simulated"), std::string::npos) << spelling;
        EXPECT_NE(slurp(messages).find("wrote " + std::string(spelling)), std::string::npos);
        EXPECT_TRUE(fs::is_regular_file(data));
    }
    EXPECT_TRUE(fs::is_symlink("/dev/stdout"));  // never replaced
    // The same recording as a plain file's.
    ASSERT_EQ(runArgv({"simulate", scenePath("fig12-hole.toml"), "--steps", "2", "-o",
                       (dir / "plain.bin").string()})
                  .exitCode,
              0);
    EXPECT_EQ(slurp(data), slurp(dir / "plain.bin"));
}

TEST(Outputs, AnOutputMayNotReplaceABufferAnImportedGltfReads) {
    const fs::path dir = freshFolder("buffer");
    // Two joints, and a buffer the file names (tinygltf reads every buffer it lists).
    std::ofstream(dir / "rig.bin") << "abcd";
    std::ofstream(dir / "rig.gltf")
        << R"({"asset":{"version":"2.0"},"buffers":[{"uri":"rig.bin","byteLength":4}],)"
           R"("nodes":[{"children":[1]},{"translation":[0,0,0.1]}],"skins":[{"joints":[0,1]}]})";
    std::ofstream(dir / "scene.toml") << "[[import]]\nfile = \"rig.gltf\"\nradius = 0.01\n";
    const CliRun check = runArgv({"check", (dir / "scene.toml").string()});
    ASSERT_EQ(check.exitCode, 0) << check.output;
    const CliRun r = runArgv({"simulate", (dir / "scene.toml").string(), "--steps", "2", "-o",
                              (dir / "rig.bin").string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("one of the run's inputs"), std::string::npos) << r.output;
    EXPECT_EQ(slurp(dir / "rig.bin"), "abcd");
}

/// Runs the program with every signal's action at its default (as a user's shell gives it) and
/// `signal` sent once its temporary is there; the wait status.
int interruptedRun(const fs::path& out, int signal) {
    std::vector<std::string> args = {ANEMONE_CLI, "simulate",   scenePath("fig12-hole.toml"),
                                     "--steps",   "1000000000", "-o",
                                     out.string()};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    sigset_t all;
    sigfillset(&all);
    posix_spawnattr_setsigdefault(&attributes, &all);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
    pid_t child = 0;
    if (::posix_spawn(&child, argv[0], nullptr, &attributes, argv.data(), environ) != 0) return -1;
    posix_spawnattr_destroy(&attributes);
    for (int k = 0; k < 500 && !anyTemporaryIn(out.parent_path()); ++k) ::usleep(10000);
    ::kill(child, signal);
    int status = 0;
    ::waitpid(child, &status, 0);
    return status;
}

TEST(Signals, EverySignalThatEndsTheRunRemovesItsTemporaries) {
    const fs::path dir = freshFolder("signals");
    const fs::path out = dir / "out.bin";
    std::ofstream(out) << "older";
    for (const int signal : {SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM,
                             SIGPROF, SIGXCPU, SIGXFSZ}) {
        const int status = interruptedRun(out, signal);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal) << strsignal(signal);
        EXPECT_FALSE(anyTemporaryIn(dir)) << strsignal(signal);
        EXPECT_EQ(slurp(out), "older") << strsignal(signal);
    }
}

TEST(Signals, ABrokenPipeEndsWithAMessageAndNoLeftover) {
    const fs::path dir = freshFolder("pipe");
    const fs::path messages = dir / "messages.txt";
    // `head -c 1` reads one byte and goes away; the rest of the recording meets a closed pipe.
    const fs::path script = dir.parent_path() / "broken-pipe.sh";
    std::ofstream(script) << fmt::format(
        "set -o pipefail\ncd '{}' && '{}' simulate {} --steps 20000 -o /dev/stdout 2> '{}' | "
        "head -c 1 > /dev/null\n",
        dir.string(), ANEMONE_CLI, scene("fig12-hole.toml"), messages.string());
    const int status = std::system(("bash '" + script.string() + "'").c_str());
    EXPECT_TRUE(WIFEXITED(status)) << status;
    EXPECT_EQ(WEXITSTATUS(status), 2) << slurp(messages);
    EXPECT_NE(slurp(messages).find("broken pipe"), std::string::npos) << slurp(messages);
    EXPECT_EQ(namesIn(dir), std::set<std::string>{"messages.txt"});
}

#if !defined(__SANITIZE_ADDRESS__)  // ASan reserves terabytes of address space up front
TEST(MemoryBudget, FollowsTheAddressSpaceLimit) {
    // 2 GiB of address space: a 30-million-node scene is refused up front, located and with the
    // fix, instead of running into std::bad_alloc.
    const fs::path dir = freshFolder("budget");
    std::ofstream(dir / "big.toml")
        << "[[fiber_grid]]\ncount = [3000, 1000]\ncenter = [0, 0, 0]\nspacing = [0.01, 0.01]\n"
           "node_count = 10\nsegment_length = 0.01\nradius = 0.001\nstiffness = 1.0\n";
    const pid_t child = ::fork();
    if (child == 0) {
        const struct rlimit limit { 2ull << 30, 2ull << 30 };
        ::setrlimit(RLIMIT_AS, &limit);
        const std::string out = (dir / "out.txt").string();
        const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::execl(ANEMONE_CLI, ANEMONE_CLI, "check", (dir / "big.toml").c_str(), nullptr);
        ::_exit(127);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    const std::string output = slurp(dir / "out.txt");
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status << output;
    EXPECT_NE(output.find("memory budget"), std::string::npos) << output;
    EXPECT_EQ(output.find("internal error"), std::string::npos) << output;
}
#endif

}  // namespace
}  // namespace anemone

namespace anemone {
namespace {

/// `check` on a 100,000-node grid in the dynamic mode for 5,000 s, with the law given.
CliRun checkGrid(const char* law) {
    const fs::path file = scratch(fmt::format("cost-{}.toml", law).c_str());
    std::ofstream(file) << fmt::format(
        "[scene]\nduration = 5000.0\n[solver]\nmode = \"dynamic\"\nbending = \"{}\"\n"
        "[[fiber_grid]]\ncount = [100, 100]\ncenter = [0, 0, 0]\nspacing = [0.01, 0.01]\n"
        "node_count = 10\nsegment_length = 0.01\nradius = 0.001\nstiffness = 1.0\n",
        law);
    return runArgv({"check", file.string()});
}

TEST(CostModel, TheBeamLawsDynamicModeIsPricedAsTheHoursItTakes) {
    // 2e5 steps of 1e6 node updates (10 substeps): about 0.3 hours for the paper's law, and
    // 11.5 times that for the beam law, past the hour that warns.
    const CliRun paper = checkGrid("paper"), beam = checkGrid("beam");
    ASSERT_EQ(paper.exitCode, 0) << paper.output;
    ASSERT_EQ(beam.exitCode, 0) << beam.output;
    EXPECT_EQ(paper.output.find("warning"), std::string::npos) << paper.output;
    EXPECT_NE(beam.output.find("hours or more"), std::string::npos) << beam.output;
    EXPECT_NE(paper.output.find("s or more at 1e+08 node updates/s"), std::string::npos)
        << paper.output;
}

}  // namespace
}  // namespace anemone
