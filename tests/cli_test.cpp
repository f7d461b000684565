// The `anemone` program: exit codes, summaries, and that bad input never creates or damages an
// output file.
#include <anemone/scene.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cli_run.hpp"

#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

namespace anemone {
namespace {

TEST(Cli, CheckPrintsOneSummaryLine) {
    const CliRun r = run("check " + scene("fig12-group.toml"));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("100 fibers, 2200 nodes, 3 singularities (1 sources, 1 holes, 1 "
                            "whirlwinds, 0 directional)"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1);
}

TEST(Cli, CheckRejectsBadScenesWithExitCode2) {
    for (const char* file : {"syntax-error.toml", "unknown-key.toml", "wrong-type.toml",
                             "negative-radius.toml", "zero-segment.toml", "nan.toml"}) {
        const CliRun r = run("check " + bad(file));
        EXPECT_EQ(r.exitCode, 2) << file << ": " << r.output;
        EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    }
    const CliRun lenient = run("check --allow-unknown-keys " + bad("unknown-key.toml"));
    EXPECT_EQ(lenient.exitCode, 0) << lenient.output;
    EXPECT_NE(lenient.output.find("did you mean 'density'?"), std::string::npos);
}

TEST(Cli, EverySubcommandHasHelp) {
    for (const char* sub : {"check", "field", "simulate", "bench"}) {
        const CliRun r = run(std::string(sub) + " --help");
        EXPECT_EQ(r.exitCode, 0) << sub;
        EXPECT_NE(r.output.find("Usage"), std::string::npos) << r.output;
    }
    EXPECT_EQ(run("frobnicate").exitCode, 2);
}

TEST(Cli, FieldPrintsTheLibrarysVelocitiesWith17Digits) {
    const CliRun r =
        run("field " + scene("fig12-source.toml"), "30 0 80\n# comment\n\n40 0 80\n-1e3 5 2.5\n");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const SceneLoadResult s = loadSceneFile(kSource / "scenes/fig12-source.toml");
    ASSERT_TRUE(s.scene);
    std::istringstream lines(r.output);
    for (const Vec3 p : {Vec3{30, 0, 80}, Vec3{40, 0, 80}, Vec3{-1e3, 5, 2.5}}) {
        Vec3 v;
        ASSERT_TRUE(lines >> v.x >> v.y >> v.z) << r.output;
        const Vec3 expected = s.scene->world.field.velocityAt(p, 0.0);
        EXPECT_EQ(v, expected);  // 17 significant digits round-trip a double exactly
    }
    // At the centre the field is finite (zero).
    EXPECT_NE(r.output.find("0 0 0\n"), std::string::npos);
    const CliRun badInput = run("field " + scene("fig12-source.toml"), "1 2 3\n1 2\n");
    EXPECT_EQ(badInput.exitCode, 2);
    EXPECT_NE(badInput.output.find("<stdin>:2: error: expected three numbers"), std::string::npos)
        << badInput.output;
}

TEST(Cli, SimulateWritesCsvAndReportsTheRun) {
    const auto out = scratch("fig12.csv");
    const CliRun r = run(fmt::format("simulate {} --steps 20 --threads 2 --out '{}'",
                                     scene("fig12-hole.toml"), out.string()));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("simulated 20 steps"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("largest segment-length error"), std::string::npos);
    EXPECT_NE(r.output.find("largest root force"), std::string::npos);
    std::ifstream in(out);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "step,time,fiber,node,x,y,z");
    std::size_t rows = 0;
    for (std::string line; std::getline(in, line);) ++rows;
    EXPECT_EQ(rows, 21u * 22u);  // frames 0..20, 22 nodes
}

TEST(Cli, SimulateWritesTheDocumentedBinary) {
    const auto out = scratch("fig12.bin");
    const CliRun r = run(fmt::format("simulate {} --duration 0.5 --out '{}'",
                                     scene("fig12-source.toml"), out.string()));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream in(out, std::ios::binary);
    char magic[8];
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic), "ANEMSIM");
    std::uint32_t version = 0, fibers = 0, frames = 0, reserved = 1;
    std::uint64_t nodes = 0;
    double dt = 0;
    in.read(reinterpret_cast<char*>(&version), 4);
    in.read(reinterpret_cast<char*>(&fibers), 4);
    in.read(reinterpret_cast<char*>(&nodes), 8);
    in.read(reinterpret_cast<char*>(&frames), 4);
    in.read(reinterpret_cast<char*>(&reserved), 4);
    in.read(reinterpret_cast<char*>(&dt), 8);
    EXPECT_EQ(version, 1u);
    EXPECT_EQ(fibers, 1u);
    EXPECT_EQ(nodes, 22u);
    EXPECT_EQ(frames, 11u);
    EXPECT_EQ(reserved, 0u);
    EXPECT_EQ(dt, 0.05);
    const auto expectedSize = 40 + 4 * fibers + frames * (16 + 24 * nodes);
    EXPECT_EQ(std::filesystem::file_size(out), expectedSize);
}

TEST(Cli, BadSceneCreatesNoOutputAndLeavesAnExistingOneIntact) {
    const auto fresh = scratch("never.csv");
    std::filesystem::remove(fresh);
    CliRun r = run(fmt::format("simulate {} --steps 5 --out '{}'", bad("negative-radius.toml"),
                               fresh.string()));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_FALSE(std::filesystem::exists(fresh));

    const auto existing = scratch("keep.csv");
    { std::ofstream(existing) << "precious\n"; }
    r = run(fmt::format("simulate {} --steps 5 --out '{}'", bad("nan.toml"), existing.string()));
    EXPECT_EQ(r.exitCode, 2);
    std::ifstream in(existing);
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(content, "precious\n");
    // No temporary file left behind.
    for (const auto& entry : std::filesystem::directory_iterator(existing.parent_path())) {
        EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
    }
}

std::string contents(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Cli, AnOutputThatIsAnInputIsRefused) {
    const auto copy = scratch("own.toml");
    std::filesystem::copy_file(kSource / "scenes/fig12-hole.toml", copy,
                               std::filesystem::copy_options::overwrite_existing);
    const std::string before = contents(copy);
    const CliRun r = runArgv({"simulate", copy.string(), "--steps", "1", "-o", copy.string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("one of the run's inputs"), std::string::npos) << r.output;
    EXPECT_EQ(contents(copy), before);
}

// A USD export goes through the same staging as every output: a folder or the scene itself is
// refused with exit 2, a bad scene leaves an existing file as it was, and --curves is refused for
// the other formats. (TinyUSDZ reads the file back in python/tests/test_usd_export.py.)
TEST(Cli, UsdExportsAreWrittenWholeOrNotAtAll) {
    const std::string scene = (kSource / "scenes/fig12-hole.toml").string();
    const auto out = scratch("hole.usda");
    std::filesystem::remove(out);
    CliRun r = runArgv({"export", scene, "-o", out.string(), "--duration", "0.2"});
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(contents(out).rfind("#usda 1.0\n", 0), 0u);
    EXPECT_NE(r.output.find("BasisCurves prims (catmull-rom)"), std::string::npos) << r.output;

    { std::ofstream(out) << "precious\n"; }
    r = runArgv({"export", (kSource / "tests/data/bad/nan.toml").string(), "-o", out.string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_EQ(contents(out), "precious\n");

    const auto folder = scratch("a-folder.usda");
    std::filesystem::create_directories(folder);
    r = runArgv({"export", scene, "-o", folder.string(), "--duration", "0.2"});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_TRUE(std::filesystem::is_directory(folder));

    const auto glb = scratch("curves.glb");
    std::filesystem::remove(glb);
    r = runArgv({"export", scene, "-o", glb.string(), "--curves", "linear"});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--curves is for .usda exports only"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(glb));
}

TEST(Cli, DevicesAreWrittenInPlaceAndFifosWithoutAReaderRefused) {
    CliRun r = runArgv({"simulate", (kSource / "scenes/fig12-hole.toml").string(), "--steps", "2",
                        "-o", "/dev/null"});
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
    const auto fifo = scratch("nobody-reads");
    std::filesystem::remove(fifo);
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    r = runArgv({"simulate", (kSource / "scenes/fig12-hole.toml").string(), "--steps", "2", "-o",
                 fifo.string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("a FIFO that nobody reads"), std::string::npos) << r.output;
    EXPECT_TRUE(std::filesystem::is_fifo(fifo));
    // With a reader, the whole output goes through it, in place.
    const auto csvFifo = scratch("read.csv");
    std::filesystem::remove(csvFifo);
    ASSERT_EQ(::mkfifo(csvFifo.c_str(), 0600), 0);
    std::string received;
    std::thread reader([&] {
        std::ifstream in(csvFifo);  // blocks until the writer opens it
        received.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    });
    for (int k = 0; k < 100 && received.empty(); ++k) {
        r = runArgv({"simulate", (kSource / "scenes/fig12-hole.toml").string(), "--steps", "2",
                     "-o", csvFifo.string()});
        if (r.exitCode == 0) break;  // else the reader was not in open() yet: try again
        ::usleep(20000);
    }
    reader.join();
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(received.rfind("step,time,fiber,node,x,y,z\n", 0), 0u) << received.substr(0, 80);
    EXPECT_EQ(std::count(received.begin(), received.end(), '\n'), 1 + 3 * 22);  // 3 frames
    EXPECT_TRUE(std::filesystem::is_fifo(csvFifo));
}

TEST(Cli, NumbersOnTheCommandLineMustBeFinite) {
    const std::string file = (kSource / "scenes/fig12-hole.toml").string();
    const auto out = scratch("never.bin");
    std::filesystem::remove(out);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"simulate", file, "--dt", "nan", "-o", out.string()},
          {"simulate", file, "--duration", "inf", "-o", out.string()},
          {"simulate", file, "--dt", "1e-12", "-o", out.string()},
          {"field", file, "--time", "1e999"}}) {
        const CliRun r = runArgv(args);
        EXPECT_EQ(r.exitCode, 2) << args[2] << " " << args[3] << "\n" << r.output;
        EXPECT_NE(r.output.find("--"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
    const CliRun points = run("field " + scene("fig12-hole.toml"), "nan nan nan\n");
    EXPECT_EQ(points.exitCode, 2) << points.output;
    EXPECT_NE(points.output.find("<stdin>:1: error"), std::string::npos) << points.output;
}

TEST(Cli, ScenesPastTheMemoryBudgetAreRefusedBeforeTheyAreBuilt) {
    CliRun r = runArgv({"check", (kSource / "scenes/reef.toml").string(), "--max-memory", "20M"});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("the memory budget of 20 MiB"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("reef.toml:"), std::string::npos) << r.output;
    r = runArgv({"bench", "--meadow", "10000000", "--nodes", "1000"});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("raise --max-memory"), std::string::npos) << r.output;
    r = runArgv({"check", (kSource / "scenes/reef.toml").string(), "--max-memory", "lots"});
    EXPECT_EQ(r.exitCode, 2) << r.output;
}

TEST(Cli, FieldReadsLinesUpToABound) {
    const CliRun r = run("field " + scene("fig12-hole.toml"), std::string(1 << 20, '1'));
    EXPECT_EQ(r.exitCode, 2) << r.output.substr(0, 200);
    EXPECT_NE(r.output.find("<stdin>:1: error: a line longer than"), std::string::npos);
}

TEST(Cli, AnInterruptedRunLeavesNoTemporaryAndTheOldOutput) {
    const auto out = scratch("interrupted.bin");
    { std::ofstream(out) << "older"; }
    std::vector<std::string> args = {
        ANEMONE_CLI, "simulate",   (kSource / "scenes/fig12-hole.toml").string(),
        "--steps",   "1000000000", "-o",
        out.string()};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    for (const int signal : {SIGTERM, SIGINT}) {
        pid_t child = 0;
        ASSERT_EQ(::posix_spawn(&child, argv[0], nullptr, nullptr, argv.data(), environ), 0);
        // Wait until the run has made its temporary (a random name beside the output), then
        // interrupt it.
        std::filesystem::path temporary;
        for (int k = 0; k < 500 && temporary.empty(); ++k) {
            for (const auto& entry : std::filesystem::directory_iterator(out.parent_path())) {
                if (entry.path().filename().string().rfind("interrupted.bin.tmp-", 0) == 0)
                    temporary = entry.path();
            }
            if (temporary.empty()) ::usleep(10000);
        }
        ASSERT_FALSE(temporary.empty());
        ::kill(child, signal);
        int status = 0;
        ::waitpid(child, &status, 0);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal);
        EXPECT_FALSE(std::filesystem::exists(temporary)) << temporary;
        EXPECT_EQ(contents(out), "older");
    }
}

TEST(Cli, StrictTurnsStepTroubleIntoExitCode3) {
    const auto dir = scratch("strict");
    const auto sceneFile = dir.parent_path() / "floppy.toml";
    {
        std::ofstream(sceneFile)
            << "[[fiber]]\nnodes = [[0, 0, 0], [0, 0, 1]]\nradius = 0.01\nstiffness = 1e-300\n"
               "[[singularity]]\nkind = \"directional\"\ndirection = [1, 0, 0]\nphi = 1.0\n";
    }
    const auto out = dir.parent_path() / "strict.bin";
    CliRun r =
        run(fmt::format("simulate '{}' --steps 3 --out '{}'", sceneFile.string(), out.string()));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("step report: 3 steps with flags; 3 clamps"), std::string::npos)
        << r.output;
    r = run(fmt::format("simulate '{}' --steps 3 --strict --out '{}'", sceneFile.string(),
                        out.string()));
    EXPECT_EQ(r.exitCode, 3) << r.output;
    r = run(fmt::format("simulate {} --steps 3 --strict --mode dynamic --out '{}'",
                        scene("fig12-source.toml"), out.string()));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("0 fibers broke"), std::string::npos) << r.output;
}

TEST(Cli, BenchPrintsNodeStepsPerSecond) {
    const CliRun r = run("bench --repetitions 3 --seconds 0.02");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    double rate = 0;
    ASSERT_EQ(std::sscanf(r.output.c_str(), "%lf node-steps/s", &rate), 1) << r.output;
    EXPECT_GT(rate, 0.0);
    EXPECT_NE(r.output.find("14760 nodes"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("kernels: "), std::string::npos) << r.output;
}

// --isa picks the build of the kernels; every build writes the same bytes, and a name that is
// not a set is refused with the list.
TEST(Cli, EveryInstructionSetWritesTheSameRun) {
    std::string reference;
    for (const char* isa : {"baseline", "avx2", "avx512", "best"}) {
        const auto out = scratch("isa.bin");
        const CliRun r =
            run(fmt::format("simulate {} --steps 30 --isa {} --out '{}'",
                            scene("fig01-fish-over-anemones.toml"), isa, out.string()));
        ASSERT_EQ(r.exitCode, 0) << isa << ": " << r.output;
        std::ifstream in(out, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), {});
        ASSERT_GT(bytes.size(), 1000u);
        if (reference.empty()) reference = bytes;
        EXPECT_TRUE(bytes == reference) << isa << " differs from baseline";
    }
    const CliRun bad = run(fmt::format("simulate {} --steps 1 --isa sse9 --out '{}'",
                                       scene("fig12-hole.toml"), scratch("x.bin").string()));
    EXPECT_EQ(bad.exitCode, 2) << bad.output;
    EXPECT_NE(bad.output.find("avx512"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace anemone
