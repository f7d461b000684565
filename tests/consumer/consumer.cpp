#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <cstdio>

int main() {
    anemone::World world(anemone::builders::paperBenchmark());
    world.step();
    const anemone::SceneLoadResult scene =
        anemone::parseScene("[fluid]\ndensity = 1000\n", "inline.toml");
    std::printf("consumer: %zu nodes, scene %s\n", world.totalNodeCount(),
                scene.scene ? "ok" : "bad");
    return world.totalNodeCount() == 14760 && scene.scene ? 0 : 1;
}
