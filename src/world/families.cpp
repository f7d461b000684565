// Families of fibers and runs of a selection of them (anemone/world.hpp): what lets a bake split
// across processes and machines.
#include <anemone/world.hpp>

#include <numeric>
#include <stdexcept>
#include <string>

namespace anemone {
namespace {

// Union-find with the smallest index as each set's root.
FiberId root(std::vector<FiberId>& parent, FiberId f) {
    while (parent[f] != f) {
        parent[f] = parent[parent[f]];
        f = parent[f];
    }
    return f;
}

void join(std::vector<FiberId>& parent, FiberId a, FiberId b) {
    a = root(parent, a);
    b = root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

}  // namespace

std::vector<FiberId> fiberFamilies(const WorldDesc& desc) {
    std::vector<FiberId> parent(desc.fibers.size());
    if (hasCanopy(desc.settings, desc.obstacles)) return parent;  // all family 0
    std::iota(parent.begin(), parent.end(), FiberId{0});
    for (FiberId f = 0; f < desc.fibers.size(); ++f) {
        const FiberDesc& fiber = desc.fibers[f];
        if (fiber.anchorFiber >= 0 && std::size_t(fiber.anchorFiber) < desc.fibers.size())
            join(parent, f, FiberId(fiber.anchorFiber));
        for (FiberId guide : fiber.guides) {
            if (guide < desc.fibers.size()) join(parent, f, guide);
        }
    }
    for (FiberId f = 0; f < parent.size(); ++f) parent[f] = root(parent, f);
    return parent;
}

WorldDesc selectFibers(const WorldDesc& desc, std::span<const FiberId> fibers) {
    constexpr FiberId kNotSelected = ~FiberId{0};
    std::vector<FiberId> renumbered(desc.fibers.size(), kNotSelected);
    for (std::size_t k = 0; k < fibers.size(); ++k) {
        if (fibers[k] >= desc.fibers.size() || (k > 0 && fibers[k] <= fibers[k - 1])) {
            std::string message = "selectFibers: the fibers must be increasing indices below ";
            message += std::to_string(desc.fibers.size());
            throw std::invalid_argument(message);
        }
        renumbered[fibers[k]] = FiberId(k);
    }
    const auto renumber = [&](FiberId f, std::size_t of) {
        if (renumbered[f] == kNotSelected) {
            std::string message = "selectFibers: fiber ";
            message += std::to_string(of);
            message += " needs fiber ";
            message += std::to_string(f);
            message += " (its anchor or guide): select whole families (fiberFamilies)";
            throw std::invalid_argument(message);
        }
        return renumbered[f];
    };
    WorldDesc selected;
    selected.settings = desc.settings;
    selected.field = desc.field;
    selected.obstacles = desc.obstacles;
    selected.fibers.reserve(fibers.size());
    for (FiberId f : fibers) {
        FiberDesc fiber = desc.fibers[f];
        if (fiber.anchorFiber >= 0)
            fiber.anchorFiber = int(renumber(FiberId(fiber.anchorFiber), f));
        for (FiberId& guide : fiber.guides) guide = renumber(guide, f);
        selected.fibers.push_back(std::move(fiber));
    }
    return selected;
}

}  // namespace anemone
