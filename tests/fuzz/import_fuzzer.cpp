// libFuzzer target for the skeleton importers: any bytes, read as an OBJ file, a glTF (JSON) or
// a binary glTF (the first byte picks which), must give chains or an error, never a crash, a
// hang, runaway memory or undefined behaviour; chains that come back keep the limits asked for.
//   cmake --preset fuzz && cmake --build --preset fuzz
//   build/fuzz/tests/fuzz/import_fuzzer -max_total_time=60 NEW_INPUTS tests/fuzz/import_corpus
#include <cstdint>
#include <cstdlib>
#include <string>

#include "scene/skeleton_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
    anemone::detail::ImportLimits limits;
    limits.maxNodesPerChain = 1000;
    limits.maxNodes = 20000;
    // External buffers may only come from a folder that holds nothing.
    limits.buffers = {1u << 20, false, "/nonexistent-anemone-fuzz"};
    std::string error;
    const auto chains =
        data[0] % 3 == 0 ? anemone::detail::importObjPolylines(bytes, limits, error)
        : data[0] % 3 == 1
            ? anemone::detail::importGltfSkin(bytes, false, "/nonexistent", limits, error)
            : anemone::detail::importGltfSkin(bytes, true, "/nonexistent", limits, error);
    if (!chains) {
        if (error.empty()) std::abort();  // every refusal says why
        return 0;
    }
    std::size_t total = 0;
    for (const auto& chain : *chains) {
        if (chain.nodes.size() > limits.maxNodesPerChain + 1) std::abort();
        if (!chain.radii.empty() && chain.radii.size() != chain.nodes.size()) std::abort();
        if (chain.parentChain >= static_cast<int>(chains->size())) std::abort();
        total += chain.nodes.size();
    }
    if (total > limits.maxNodes + chains->size()) std::abort();
    return 0;
}
