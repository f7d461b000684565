// Hostile input, class by class (docs/robustness.md): each test feeds one kind of input written to
// hurt and checks that it is refused with a located message, or gives a correct result, without
// a crash, a hang, a file read it should not read, or memory it should not take.
#include <anemone/scene.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scene/diagnostics.hpp"
#include "scene/toml_nesting.hpp"

extern char** environ;

namespace anemone {
namespace {

namespace fs = std::filesystem;

std::string messages(const SceneLoadResult& r) {
    std::string out;
    for (const Diagnostic& d : r.diagnostics) out += d.format() + "\n";
    return out;
}

/// A scratch folder of its own for each test.
fs::path folder(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / fmt::format("anemone-hostile-{}-{}", ::getpid(), name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void write(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

/// The first error, which must be placed at `line` in the file and carry `keyPath`.
const Diagnostic& firstError(const SceneLoadResult& r) {
    for (const Diagnostic& d : r.diagnostics) {
        if (d.severity == Diagnostic::Severity::Error) return d;
    }
    static const Diagnostic none;
    ADD_FAILURE() << "no error in:\n" << messages(r);
    return none;
}

// ---- nesting ------------------------------------------------------------------------------

TEST(HostileNesting, DeepDottedKeysAndHeadersAreRefusedBeforeTheParserRecurses) {
    // 50,000 levels in 100 KB overflowed the TOML library's stack (SIGSEGV).
    std::string dotted = "a";
    for (int k = 0; k < 50000; ++k) dotted += ".a";
    std::string header = "[b";
    for (int k = 0; k < 50000; ++k) header += ".b";
    for (const std::string& text :
         {dotted + " = 1\n", "x = 1\n" + header + "]\n",
          "deep = " + std::string(100000, '[') + std::string(100000, ']')}) {
        const SceneLoadResult r = parseScene(text, "deep.toml");
        const Diagnostic& d = firstError(r);
        EXPECT_NE(d.message.find("nest more than 64 levels"), std::string::npos) << d.format();
        EXPECT_GT(d.line, 0);
        EXPECT_GT(d.column, 0);
    }
}

TEST(HostileNesting, InlineTablesAndKeysAddUpAndStringsDoNotCount) {
    // 40 dotted levels inside 30 inline tables: each alone is fine, together too deep.
    std::string inner = "k";
    for (int k = 0; k < 40; ++k) inner += ".k";
    std::string text = "t = ";
    for (int k = 0; k < 30; ++k) text += "{ a = ";
    text += "{ " + inner + " = 1 }";
    for (int k = 0; k < 30; ++k) text += " }";
    EXPECT_TRUE(detail::findExcessiveNesting(text + "\n", kMaxSceneNesting).has_value());
    // Brackets, braces and dots inside strings and comments are text, not nesting.
    const std::string quoted = "name = \"" + std::string(1000, '[') + "\"\n" + "# " +
                               std::string(1000, '{') + "\n" + "'a.b.c' = '''" +
                               std::string(1000, '.') + "'''\n" + "[\"x.y\".z]\nw = [[1], [2]]\n";
    EXPECT_FALSE(detail::findExcessiveNesting(quoted, kMaxSceneNesting).has_value());
    // And every shipped scene is well within the limit.
    for (const auto& entry : fs::directory_iterator(fs::path(ANEMONE_SOURCE_DIR) / "scenes")) {
        std::ifstream in(entry.path());
        const std::string scene((std::istreambuf_iterator<char>(in)), {});
        EXPECT_FALSE(detail::findExcessiveNesting(scene, 8).has_value()) << entry.path();
    }
}

// ---- imports ------------------------------------------------------------------------------

SceneLoadResult importing(const fs::path& dir, const std::string& file,
                          SceneLoadOptions options = {}) {
    write(dir / "scene.toml", fmt::format("[[import]]\nfile = \"{}\"\nradius = 0.001\n", file));
    return loadSceneFile(dir / "scene.toml", options);
}

void expectImportRefused(const SceneLoadResult& r, const std::string& part) {
    const Diagnostic& d = firstError(r);
    EXPECT_EQ(d.line, 2) << d.format();
    EXPECT_EQ(d.keyPath, "import[0].file") << d.format();
    EXPECT_NE(d.message.find(part), std::string::npos) << d.format();
}

TEST(HostileImports, OnlyRegularFilesOfABoundedSizeAreRead) {
    const fs::path dir = folder("regular");
    ASSERT_EQ(::mkfifo((dir / "fifo.obj").c_str(), 0600), 0);  // would block forever
    fs::create_symlink("/dev/zero", dir / "zero.obj");         // would read without end
    fs::create_symlink("b.obj", dir / "a.obj");
    fs::create_symlink("a.obj", dir / "b.obj");
    fs::create_directory(dir / "folder.obj");
    { std::ofstream sparse(dir / "sparse.obj"); }
    fs::resize_file(dir / "sparse.obj", std::uintmax_t(10) << 30);  // 10 GiB, nothing on disk
    expectImportRefused(importing(dir, "fifo.obj"), "not a regular file");
    SceneLoadOptions anywhere;  // /dev/zero lies outside the folder: let that rule pass
    anywhere.allowOutsideFiles = true;
    expectImportRefused(importing(dir, "zero.obj"), "lies outside");
    expectImportRefused(importing(dir, "zero.obj", anywhere), "not a regular file");
    expectImportRefused(importing(dir, "a.obj"), "symbolic links");
    expectImportRefused(importing(dir, "folder.obj"), "a folder");
    expectImportRefused(importing(dir, "sparse.obj"), "at most 67108864 are read");
    expectImportRefused(importing(dir, std::string(5000, 'n') + ".obj"), "too long");
}

TEST(HostileImports, NothingOutsideTheScenesFolderIsReadOrDescribedUnlessAllowed) {
    const fs::path dir = folder("outside");
    fs::create_directory(dir / "scene");
    write(dir / "secret.obj", "v 0 0 0\nv 0 0 1\nl 1 2\n");
    fs::create_symlink(dir / "secret.obj", dir / "scene" / "link.obj");
    expectImportRefused(importing(dir / "scene", "../secret.obj"), "outside");
    expectImportRefused(importing(dir / "scene", "link.obj"), "outside");
    // A glTF's buffer: refused the same way whether or not the file exists, so the message
    // tells nothing about files elsewhere (the wrong byteLength's message gave their sizes).
    auto withBuffer = [&](const char* uri) {
        write(dir / "scene" / "buffer.gltf",
              fmt::format(
                  R"({{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{}","byteLength":3}}],)"
                  R"("nodes":[{{}}],"skins":[{{"joints":[0]}}]}})",
                  uri));
        return importing(dir / "scene", "buffer.gltf");
    };
    const std::string existing = firstError(withBuffer("../secret.obj")).message;
    const std::string missing = firstError(withBuffer("../no-such-file")).message;
    EXPECT_NE(existing.find("refused: it lies outside"), std::string::npos) << existing;
    EXPECT_EQ(existing.substr(existing.find("refused")), missing.substr(missing.find("refused")));
    // An absolute URI is a path inside the glTF's folder, where there is no such file.
    expectImportRefused(withBuffer("/etc/hostname"), "does not exist");
    SceneLoadOptions allow;
    allow.allowOutsideFiles = true;
    const SceneLoadResult allowed = importing(dir / "scene", "../secret.obj", allow);
    ASSERT_TRUE(allowed.scene) << messages(allowed);
    EXPECT_EQ(allowed.scene->world.fibers.size(), 1u);
    EXPECT_EQ(allowed.scene->sources.size(), 2u);  // the scene and the import
}

std::string gltfWith(const std::string& nodes, const std::string& joints,
                     const std::string& extra = "") {
    return fmt::format(R"({{"asset":{{"version":"2.0"}},"nodes":{},"skins":[{{"joints":{}}}]{}}})",
                       nodes, joints, extra);
}

TEST(HostileImports, JointGraphsThatAreNotTreesAreRefused) {
    const fs::path dir = folder("graphs");
    std::string chain = "[", dag = "[", joints = "[";
    for (int k = 0; k < 300000; ++k) {
        chain += fmt::format(R"({}{{"children":[{}],"translation":[0,0,0.001]}})", k ? "," : "",
                             k + 1 < 300000 ? fmt::format("{}", k + 1) : "");
        joints += fmt::format("{}{}", k ? "," : "", k);
    }
    chain += "]";
    joints += "]";
    for (int k = 0; k < 40; ++k)
        dag += fmt::format(R"({}{{"children":[{}]}})", k ? "," : "",
                           k + 1 < 40 ? fmt::format("{0},{0}", k + 1) : "");
    dag += "]";
    const std::pair<std::string, std::string> cases[] = {
        {gltfWith(R"([{"children":[1]},{"children":[0]}])", "[0,1]"), "cycle"},
        {gltfWith(R"([{"children":[0]},{}])", "[0,1]"), "its own child"},
        {gltfWith(dag, "[0,1,2,3]"), "twice"},  // 2^40 paths, once
        {gltfWith(R"([{"children":[2]},{"children":[2]},{}])", "[0,1,2]"), "a child of both"},
        {gltfWith(chain, joints), "more than 100000 nodes"},
        {gltfWith(R"([{},{}])", "[0,0]"), "twice"},
        {gltfWith(R"([{"children":[7]}])", "[0]"), "there are 1 nodes"},
        // 2,000,000 nested arrays overflowed the JSON library's stack (SIGSEGV).
        {gltfWith("[{}]", "[0]",
                  R"(,"extras":)" + std::string(2000000, '[') + std::string(2000000, ']')),
         "nests more than 64 levels"},
    };
    for (const auto& [text, part] : cases) {
        write(dir / "skin.gltf", text);
        expectImportRefused(importing(dir, "skin.gltf"), part);
    }
    // The same inside a binary glTF's JSON chunk.
    const std::string json =
        gltfWith("[{}]", "[0]", R"(,"extras":)" + std::string(100, '[') + std::string(100, ']'));
    std::string glb = "glTF";
    const auto u32 = [&glb](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(static_cast<std::uint32_t>(20 + json.size()));
    u32(static_cast<std::uint32_t>(json.size()));
    glb += "JSON" + json;
    write(dir / "deep.glb", glb);
    expectImportRefused(importing(dir, "deep.glb"), "nests more than 64 levels");
    // An embedded image is never decoded: a broken one does not matter.
    write(dir / "image.gltf", gltfWith(R"([{"children":[1]},{"translation":[0,0,0.01]}])", "[0,1]",
                                       R"(,"images":[{"uri":"data:image/png;base64,AAAAAAAA"}])"));
    const SceneLoadResult r = importing(dir, "image.gltf");
    ASSERT_TRUE(r.scene) << messages(r);
    EXPECT_EQ(r.scene->world.fibers.size(), 1u);
}

TEST(HostileImports, PolylinesKeepTheFiberLimitsAndAreNeverSilentlyEmpty) {
    const fs::path dir = folder("obj");
    write(dir / "one.obj", "v 0 0 0\nl 1\n");
    expectImportRefused(importing(dir, "one.obj"), "1 vertex; a fiber needs at least 2");
    std::string big;
    for (int k = 0; k < 100001; ++k) big += fmt::format("v 0 0 {}\n", k * 0.001);
    big += "l";
    for (int k = 1; k <= 100001; ++k) big += fmt::format(" {}", k);
    write(dir / "big.obj", big + "\n");
    expectImportRefused(importing(dir, "big.obj"), "more than 100000 nodes");
    write(dir / "points.obj", "v 0 0 0\nv 1 0 0\n");
    expectImportRefused(importing(dir, "points.obj"), "no polylines");
}

// ---- costs --------------------------------------------------------------------------------

TEST(HostileCosts, GeneratorsAreRefusedBeforeTheyBuildPastTheBudget) {
    SceneLoadOptions small;
    small.memoryBudget = 256u << 20;
    const std::pair<const char*, const char*> cases[] = {
        // 10^6 anemones: refused from the grid's count, before one is placed.
        {"[[anemone]]\nspecies = \"actinia-fragacea\"\n"
         "grid = { count = [1000, 1000], spacing = [0.1, 0.1] }\n",
         "anemone[0]"},
        // Tables each under the limit that add up past it.
        {"[[fiber_grid]]\ncount = [500, 100]\nspacing = [0.01, 0.01]\nnode_count = 10\n"
         "segment_length = 0.01\nradius = 0.001\n"
         "[[fiber_grid]]\ncount = [500, 100]\nspacing = [0.01, 0.01]\nnode_count = 10\n"
         "segment_length = 0.01\nradius = 0.001\n",
         "fiber_grid[1]"},
        // A very thin strip: one row of shoots along 10^12 m.
        {"[[seagrass]]\nsize = [1e12, 1e-3]\nshoot_density = 1\n", "seagrass[0]"},
        {"[[guided_plant]]\nguides = 100000\ninterpolated = 1000000\nnode_count = 100\n",
         "guided_plant[0]"},
    };
    for (const auto& [text, table] : cases) {
        const SceneLoadResult r = parseScene(text, "costly.toml", small);
        const Diagnostic& d = firstError(r);
        EXPECT_EQ(d.keyPath, table) << d.format();
        EXPECT_GT(d.line, 0) << d.format();
        EXPECT_NE(d.message.find("the memory budget of 256 MiB"), std::string::npos) << d.format();
    }
    const SceneLoadResult strip =
        parseScene("[terrain]\nsize = [1e12, 1e-3]\ncell_size = 1e4\n", "strip.toml");
    EXPECT_NE(firstError(strip).message.find("height samples"), std::string::npos);
}

/// Peak resident memory of `anemone ARGS...` run as a child, bytes: its VmHWM, read until it
/// exits. (The child's rusage would count this test process's memory: a forked or vforked child
/// is charged its parent's pages until it execs.)
std::uint64_t peakResidentBytesOf(std::vector<std::string> args) {
    args.insert(args.begin(), ANEMONE_CLI);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t child = 0;
    EXPECT_EQ(::posix_spawn(&child, argv[0], nullptr, nullptr, argv.data(), environ), 0);
    std::uint64_t peakKiB = 0;
    int status = 0;
    while (::waitpid(child, &status, WNOHANG) == 0) {
        std::ifstream proc(fmt::format("/proc/{}/status", child));
        for (std::string line; std::getline(proc, line);) {
            if (line.rfind("VmHWM:", 0) == 0)
                peakKiB = std::max<std::uint64_t>(peakKiB, std::stoull(line.substr(6)));
        }
        ::usleep(2000);
    }
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << args[1];
    return peakKiB * 1024;
}

TEST(HostileCosts, TheMemoryEstimateBoundsWhatARunTakes) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer's red zones and quarantine are not what a run takes";
#endif
    const fs::path dir = folder("memory");
    for (const char* precision : {"double", "single"}) {
        const std::string text = fmt::format(
            "[solver]\nprecision = \"{}\"\n[[fiber_grid]]\ncount = [300, 100]\n"
            "spacing = [0.01, 0.01]\nnode_count = 12\nsegment_length = 0.01\nradius = 0.001\n",
            precision);
        write(dir / "grid.toml", text);
        SceneLoadResult r = parseScene(text, "grid.toml");
        ASSERT_TRUE(r.scene);
        const SceneCost cost = estimateCost(r.scene->world);
        EXPECT_EQ(cost.nodes, 360000u);
        const std::uint64_t peak =
            peakResidentBytesOf({"simulate", (dir / "grid.toml").string(), "--steps", "2", "-o",
                                 (dir / "grid.bin").string()});
        // An upper bound, and not a wildly loose one.
        EXPECT_LE(peak, cost.memoryBytes) << precision;
        EXPECT_GE(peak, cost.memoryBytes / 3) << precision;
    }
}

TEST(HostileCosts, SuggestionsStayCheapForHugeNamesAndManyTypos) {
    EXPECT_EQ(detail::closestName(std::string(1 << 20, 'd'), {"density", "drag"}), "");
    EXPECT_EQ(detail::closestName("densty", {"density", "drag"}), "density");
    // 30,000 misspelt carrier names among 30,000 carriers: at most 200 diagnostics are kept,
    // and the rest are counted in one last line.
    std::string text;
    for (int k = 0; k < 30000; ++k)
        text += fmt::format("[[carrier]]\nname = \"fish{:05d}\"\npath = [0, 0, 0]\n", k);
    for (int k = 0; k < 30000; ++k)
        text +=
            fmt::format("[[singularity]]\nkind = \"hole\"\nphi = 1\ncarrier = \"fisj{:05d}\"\n", k);
    const SceneLoadResult r = parseScene(text, "typos.toml");
    EXPECT_FALSE(r.scene);
    EXPECT_EQ(r.diagnostics.size(), 201u);
    EXPECT_NE(r.diagnostics.back().message.find("29800 more problems"), std::string::npos)
        << r.diagnostics.back().format();
}

// ---- one validation -----------------------------------------------------------------------

TEST(HostileValidation, WhatTheWorldWouldRefuseTheLoaderRefusesAtTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {"[[fiber]]\nnodes = [[0, 0, 0], [1e308, 1e308, 1e308]]\nradius = 0.1\n",
         "past the largest number"},
        {"[[fiber]]\nnodes = [[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 3]]\n"
         "radius = { base = 1e-300, ratio = 1e-300 }\n",
         "must be finite and > 0"},
        {"[[anemone]]\nspecies = \"actinia-fragacea\"\n"
         "grid = { count = [1.9, 2.5], spacing = [0.1, 0.1] }\n",
         "expected an integer"},
        {"[solver]\ntime_step = 1e-12\n", "out of range"},
    };
    for (const auto& [text, part] : cases) {
        const SceneLoadResult r = parseScene(text, "bad.toml");
        const Diagnostic& d = firstError(r);
        EXPECT_GT(d.line, 0) << d.format();
        EXPECT_NE(d.message.find(part), std::string::npos) << d.format();
    }
}

}  // namespace
}  // namespace anemone
