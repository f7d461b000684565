// libFuzzer target for the readers behind Python's read_simulation and read_bake: any bytes, read
// as a whole binary recording or as a bake's manifest.json (the first byte picks which), must give
// a checked result or an error, never a crash, a hang or undefined behaviour; what comes back keeps
// the promises the Python side relies on (a size that is exactly the header and the frames, every
// fiber in exactly one shard).
//   cmake --preset fuzz && cmake --build --preset fuzz
//   build/fuzz/tests/fuzz/bake_fuzzer -max_total_time=60 NEW_INPUTS tests/fuzz/bake_corpus
#include <anemone/simulation_file.hpp>

#include <cstdint>
#include <cstdlib>
#include <numeric>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    std::string error;
    if (data[0] % 2 == 0) {
        const std::span<const unsigned char> bytes(data + 1, size - 1);
        const auto header = anemone::readSimulationHeader(bytes, error);
        if (!header) {
            if (error.empty()) std::abort();  // every refusal says why
            return 0;
        }
        const std::uint64_t sum =
            std::accumulate(header->nodeCounts.begin(), header->nodeCounts.end(), std::uint64_t{0});
        if (sum != header->nodeCount || header->frameBytes != 16 + 24 * sum) std::abort();
        if (header->framesOffset + header->frameBytes * header->frameCount != bytes.size())
            std::abort();
        return 0;
    }
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    const auto manifest = anemone::readBakeManifest(text, error);
    if (!manifest) {
        if (error.empty()) std::abort();
        return 0;
    }
    std::vector<bool> seen(manifest->fiberCount, false);
    for (const auto& shard : manifest->shards) {
        if (shard.file.empty() || shard.file.find('/') != std::string::npos) std::abort();
        for (const std::uint32_t fiber : shard.fibers) {
            if (fiber >= manifest->fiberCount || seen[fiber]) std::abort();
            seen[fiber] = true;
        }
    }
    for (const bool s : seen)
        if (!s) std::abort();
    return 0;
}
