// libFuzzer target: any bytes given to the scene parser must give a scene or diagnostics, never a
// crash, a hang or undefined behaviour; a scene that loads must step without non-finite output.
//   cmake --preset fuzz && cmake --build --preset fuzz
//   build/fuzz/tests/fuzz/scene_fuzzer -max_total_time=60 NEW_INPUTS tests/fuzz/corpus scenes
//   tests/data/bad
#include <anemone/scene.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const anemone::SceneLoadResult result = anemone::parseScene(text, "fuzz.toml");
    for (const anemone::Diagnostic& d : result.diagnostics) {
        if (d.message.empty()) std::abort();  // every diagnostic says something
        (void)d.format();
    }
    if (!result.scene) return 0;
    std::size_t nodes = 0;
    for (const anemone::FiberDesc& f : result.scene->world.fibers) nodes += f.restNodes.size();
    if (nodes > 20000) return 0;  // keep each input fast
    anemone::WorldDesc desc = result.scene->world;
    desc.settings.solver.threads = 1;
    desc.settings.solver.substeps = std::min(desc.settings.solver.substeps, 4);
    desc.settings.solver.iterations = std::min(desc.settings.solver.iterations, 4);
    anemone::World world(desc);
    for (int k = 0; k < 3; ++k) world.step();
    for (anemone::FiberId f = 0; f < world.fiberCount(); ++f) {
        for (int i = 0; i < world.nodeCount(f); ++i) {
            const anemone::Vec3 p = world.nodePosition(f, i);
            if (!std::isfinite(p.x + p.y + p.z)) std::abort();
        }
    }
    return 0;
}
