// The smallest embedding of anemone: a world built in code, a fish driven by the host every
// frame, node positions read back. Set-up, update, read: top to bottom.
#include <anemone/anemone.hpp>

#include <cmath>
#include <cstdio>

int main() {
    using namespace anemone;

    // Set-up: a 4 x 4 patch of seagrass-like fibers, 12 nodes of 2 cm each.
    WorldDesc desc;
    builders::FiberGrid grid;
    grid.countX = grid.countY = 4;
    grid.spacingX = grid.spacingY = 0.05;
    grid.nodeCount = 12;
    grid.segmentLength = 0.02;
    grid.radii = linearRadii(grid.nodeCount, 0.002, 0.001);
    grid.stiffness = 2e6;
    builders::addFiberGrid(desc, grid);

    // A gentle current along +x.
    Singularity current;
    current.kind = SingularityKind::Directional;
    current.axis = Vec3{1, 0, 0};
    current.phi = 0.1;  // m/s
    desc.field.singularities.push_back(current);

    // A fish the host moves itself: a Hole that attracts the fibers.
    Singularity fish;
    fish.kind = SingularityKind::Hole;
    fish.phi = 0.001;   // m^3/s
    fish.phiMax = 0.3;  // m/s
    desc.field.singularities.push_back(fish);
    const std::size_t fishIndex = desc.field.singularities.size() - 1;

    World world(desc);

    // Update: 100 frames of 50 ms; the "game" swims the fish in a circle over the patch.
    for (int frame = 0; frame < 100; ++frame) {
        const double t = world.time();
        world.field().singularities[fishIndex].center.set(
            Vec3{0.15 * std::cos(t), 0.15 * std::sin(t), 0.3});
        world.step();  // 50 ms
    }

    // Read: where the tip of the first fiber is now, and its frame.
    const FiberId first = 0;
    const int tip = world.nodeCount(first) - 1;
    const Vec3 p = world.nodePosition(first, tip);
    const NodeFrame frame = world.nodeFrame(first, tip);
    std::printf("t = %.2f s: tip of fiber 0 at (%.4f, %.4f, %.4f) m, tangent (%.3f, %.3f, %.3f)\n",
                world.time(), p.x, p.y, p.z, frame.tangent.x, frame.tangent.y, frame.tangent.z);
    std::printf("root force %.3g N, segment-length error %.2g\n",
                glm::length(world.rootForce(first)), world.maxSegmentLengthError());
    return 0;
}
