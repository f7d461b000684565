// The scene file schema: what each table and key means, its default and its allowed values.
// Every key here has a line in docs/scene-format.md.
#include <anemone/builders.hpp>
#include <anemone/model.hpp>
#include <anemone/scene.hpp>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <unordered_map>

#include "../field/canopy.hpp"
#include "diagnostics.hpp"
#include "input_file.hpp"
#include "scene_reader.hpp"
#include "skeleton_import.hpp"
#include "toml_nesting.hpp"

namespace anemone {
namespace {

using detail::NumberRule;
using detail::TableReader;
using detail::ValueReader;

constexpr auto kMaxFiberNodes = static_cast<long long>(kMaxNodesPerFiber);
// Real anemones have tens to a few hundred tentacles; the spiral placement tests each against
// the others, so a bound keeps one anemone's placement well under a second.
constexpr long long kMaxTentacles = 5000;

/// The scene's nodes, counted as its tables are read, against the most it may have: the
/// format's limit, or fewer when the memory budget (SceneLoadOptions::memoryBudget) allows
/// fewer. Every table that makes fibers reserves its nodes before it builds anything.
class NodeBudget {
public:
    NodeBudget(std::uint64_t memoryBytes, Precision precision) : memoryBytes_(memoryBytes) {
        const std::uint64_t fixed = estimateMemory(0, 0, precision);
        const std::uint64_t perNode = estimateMemory(0, 1, precision) - fixed;
        const std::uint64_t fits = memoryBytes > fixed ? (memoryBytes - fixed) / perNode : 0;
        limit_ = static_cast<std::size_t>(std::min<std::uint64_t>(kMaxSceneNodes, fits));
    }
    /// Counts `nodes` for the table (a double: an estimate from hostile sizes may be huge);
    /// false, after an error located at the table, when they do not fit.
    bool reserve(TableReader& table, double nodes) {
        if (double(used_) + nodes <= double(limit_)) {
            used_ += static_cast<std::size_t>(nodes);
            return true;
        }
        table.values().sink().error(
            table.table().source(), table.path(),
            fmt::format("this table makes {:.4g} nodes; with the {} before it that is more than "
                        "the {} this scene may have ({}); make it smaller",
                        nodes, used_, limit_, limitReason()));
        return false;
    }
    /// Replaces an estimate by what the table actually made; false (after an error) if that no
    /// longer fits.
    bool settle(TableReader& table, std::size_t estimated, std::size_t actual) {
        used_ -= estimated;
        return reserve(table, double(actual));
    }
    [[nodiscard]] std::size_t remaining() const { return limit_ - used_; }

private:
    [[nodiscard]] std::string limitReason() const {
        if (limit_ == kMaxSceneNodes) return "the most any scene may have";
        return fmt::format(
            "what the memory budget of {} MiB allows; the command line's "
            "--max-memory raises it",
            memoryBytes_ >> 20);
    }
    std::uint64_t memoryBytes_;
    std::size_t limit_ = 0, used_ = 0;
};

/// What the tables of one file share while it is read.
struct Loading {
    SceneLoadOptions options;
    std::filesystem::path folder;  ///< the scene file's, for imports
    NodeBudget& nodes;
    std::vector<std::filesystem::path>& sources;
};

// ---- tracks --------------------------------------------------------------------------------

template <class T>
std::optional<T> readKeyValue(ValueReader& values, const toml::array& key, const std::string& path,
                              const NumberRule& rule, bool nonZero);

template <>
std::optional<double> readKeyValue(ValueReader& values, const toml::array& key,
                                   const std::string& path, const NumberRule& rule, bool) {
    if (key.size() != 2) {
        values.sink().error(key.source(), path,
                            fmt::format("a key is [time, value], got an array of {}", key.size()));
        return std::nullopt;
    }
    return values.number(*key.get(1), path + "[1]", rule);
}

template <>
std::optional<Vec3> readKeyValue(ValueReader& values, const toml::array& key,
                                 const std::string& path, const NumberRule& rule, bool nonZero) {
    if (key.size() != 4) {
        values.sink().error(
            key.source(), path,
            fmt::format("a key is [time, x, y, z], got an array of {}", key.size()));
        return std::nullopt;
    }
    Vec3 v;
    for (std::size_t k = 0; k < 3; ++k) {
        const auto c = values.number(*key.get(k + 1), fmt::format("{}[{}]", path, k + 1), rule);
        if (!c) return std::nullopt;
        v[static_cast<glm::length_t>(k)] = *c;
    }
    if (nonZero && v == Vec3{0, 0, 0}) {
        values.sink().error(key.source(), path,
                            "must not be [0, 0, 0]: a direction needs a length");
        return std::nullopt;
    }
    return v;
}

template <class T>
std::optional<T> readConstant(ValueReader& values, const toml::node& node, const std::string& path,
                              const NumberRule& rule, bool nonZero) {
    if constexpr (std::is_same_v<T, double>) {
        return values.number(node, path, rule);
    } else {
        return values.vec3(node, path, rule, nonZero);
    }
}

/// A value that may be animated: a constant, or { keys = [[t, ...], ...], interpolation, ends }.
template <class T>
std::optional<Track<T>> readTrack(TableReader& table, std::string_view key, const NumberRule& rule,
                                  bool nonZero = false) {
    const toml::node* node = table.find(key);
    if (node == nullptr) return std::nullopt;
    ValueReader& values = table.values();
    const std::string path = table.pathOf(key);
    const auto* animated = node->as_table();
    if (animated == nullptr) {
        const auto constant = readConstant<T>(values, *node, path, rule, nonZero);
        if (!constant) return std::nullopt;
        return Track<T>(*constant);
    }
    TableReader trackTable(values, *animated, path);
    const char* shape =
        std::is_same_v<T, double> ? "[[time, value], ...]" : "[[time, x, y, z], ...]";
    const toml::node* keysNode = trackTable.require("keys", shape);
    const auto interpolation = trackTable.enumeration("interpolation", Interpolation::Linear);
    const auto ends = trackTable.enumeration("ends", Extrapolation::Clamp);
    if (keysNode == nullptr) return std::nullopt;
    const auto* array = keysNode->as_array();
    if (array == nullptr || array->empty()) {
        values.sink().error(keysNode->source(), trackTable.pathOf("keys"),
                            fmt::format("expected a non-empty array of keys {}", shape));
        return std::nullopt;
    }
    std::vector<Key<T>> keys;
    bool ok = true;
    for (std::size_t k = 0; k < array->size(); ++k) {
        const std::string keyPath = fmt::format("{}.keys[{}]", path, k);
        const auto* entry = array->get(k)->as_array();
        if (entry == nullptr || entry->empty()) {
            values.sink().error(array->get(k)->source(), keyPath,
                                fmt::format("expected a key {}, got {}", shape,
                                            detail::describeType(*array->get(k))));
            ok = false;
            continue;
        }
        const auto time = values.number(*entry->get(0), keyPath + "[0]", NumberRule::any("s"));
        const auto value = readKeyValue<T>(values, *entry, keyPath, rule, nonZero);
        if (!time || !value) {
            ok = false;
            continue;
        }
        if (!keys.empty() && !(*time > keys.back().time)) {
            values.sink().error(
                entry->source(), keyPath + "[0]",
                fmt::format("key time {:g} s is not after the previous key's {:g} s; "
                            "keys must be in strictly increasing time order",
                            *time, keys.back().time));
            ok = false;
            continue;
        }
        keys.push_back({*time, *value});
    }
    if (!ok) return std::nullopt;
    return Track<T>(std::move(keys), interpolation, ends);
}

// ---- fibers --------------------------------------------------------------------------------

/// `radius = r | { base, tip } | { base, ratio }`: a profile that fits any node count.
struct RadiusProfile {
    enum class Kind { Constant, Linear, Geometric } kind = Kind::Constant;
    double base = 0.0, tip = 0.0, ratio = 1.0;
    [[nodiscard]] std::vector<double> radii(int nodeCount) const {
        switch (kind) {
            case Kind::Linear:
                return linearRadii(nodeCount, base, tip);
            case Kind::Geometric:
                return geometricRadii(nodeCount, base, ratio);
            case Kind::Constant:
                break;
        }
        return std::vector<double>(static_cast<std::size_t>(nodeCount), base);
    }
};

std::optional<RadiusProfile> readRadiusProfile(TableReader& table, const toml::node& radiusNode) {
    ValueReader& values = table.values();
    RadiusProfile profile;
    if (const auto* t = radiusNode.as_table()) {
        TableReader p(values, *t, table.pathOf("radius"));
        const toml::node* baseNode = p.require("base", "radius at the root, m");
        const auto base =
            baseNode ? values.number(*baseNode, p.pathOf("base"), NumberRule::positive("m"))
                     : std::nullopt;
        const toml::node* tipNode = p.find("tip");
        const toml::node* ratioNode = p.find("ratio");
        if (tipNode && ratioNode) {
            values.sink().error(
                ratioNode->source(), p.pathOf("ratio"),
                "give either 'tip' (linear profile) or 'ratio' (geometric), not both");
            return std::nullopt;
        }
        if (!base) return std::nullopt;
        profile.base = *base;
        if (ratioNode) {
            const auto ratio =
                values.number(*ratioNode, p.pathOf("ratio"), NumberRule::positive(""));
            if (!ratio) return std::nullopt;
            profile.kind = RadiusProfile::Kind::Geometric;
            profile.ratio = *ratio;
        } else if (tipNode) {
            const auto tip = values.number(*tipNode, p.pathOf("tip"), NumberRule::positive("m"));
            if (!tip) return std::nullopt;
            profile.kind = RadiusProfile::Kind::Linear;
            profile.tip = *tip;
        }
        return profile;
    }
    const auto r = values.number(radiusNode, table.pathOf("radius"), NumberRule::positive("m"));
    if (!r) return std::nullopt;
    profile.base = *r;
    return profile;
}

/// `radii = [...]` (one per node) or a `radius` profile.
std::optional<std::vector<double>> readRadii(TableReader& table, int nodeCount) {
    ValueReader& values = table.values();
    const toml::node* radiiNode = table.find("radii");
    const toml::node* radiusNode = table.find("radius");
    if (radiiNode && radiusNode) {
        values.sink().error(radiusNode->source(), table.pathOf("radius"),
                            "give either 'radius' or 'radii', not both");
        return std::nullopt;
    }
    if (radiiNode) {
        const auto* array = radiiNode->as_array();
        if (array == nullptr || array->size() != static_cast<std::size_t>(nodeCount)) {
            values.sink().error(
                radiiNode->source(), table.pathOf("radii"),
                fmt::format("expected an array of {} radii (one per node, m), got {}", nodeCount,
                            array ? fmt::format("{} values", array->size())
                                  : detail::describeType(*radiiNode)));
            return std::nullopt;
        }
        std::vector<double> radii;
        for (std::size_t i = 0; i < array->size(); ++i) {
            const auto r =
                values.number(*array->get(i), fmt::format("{}[{}]", table.pathOf("radii"), i),
                              NumberRule::positive("m"));
            if (!r) return std::nullopt;
            radii.push_back(*r);
        }
        return radii;
    }
    if (radiusNode == nullptr) {
        values.sink().error(
            table.table().source(), table.pathOf("radius"),
            "missing required key 'radius' (m: a number, { base, tip } or { base, ratio }) "
            "or 'radii' (one per node)");
        return std::nullopt;
    }
    const auto profile = readRadiusProfile(table, *radiusNode);
    if (!profile) return std::nullopt;
    return profile->radii(nodeCount);
}

void readMaterial(TableReader& table, FiberDesc& fiber) {
    fiber.stiffness = table.number("stiffness", 1.0, NumberRule::positive("N/m^(n+1)"));
    fiber.exponent = table.number("exponent", 2.0, NumberRule::between(0.0, kMaxExponent, ""));
    fiber.density = table.number("density", 0.0, NumberRule::nonNegative("kg/m^3"));
    fiber.youngModulus =
        table.number("young_modulus", fiber.youngModulus, NumberRule::positive("Pa"));
    fiber.thickness = table.number("thickness", 0.0, NumberRule::nonNegative("m"));
    fiber.breakingForce =
        table.number("breaking_force", fiber.breakingForce, NumberRule::positive("N"));
}

std::optional<FiberDesc> readFiber(TableReader& table, NodeBudget& budget) {
    ValueReader& values = table.values();
    const toml::node* nodesNode =
        table.require("nodes", "rest positions [[x, y, z], ...], m, root first");
    FiberDesc fiber;
    readMaterial(table, fiber);
    if (nodesNode == nullptr) return std::nullopt;
    const auto* array = nodesNode->as_array();
    if (array == nullptr || array->size() < 2 ||
        array->size() > static_cast<std::size_t>(kMaxFiberNodes)) {
        values.sink().error(
            nodesNode->source(), table.pathOf("nodes"),
            fmt::format("expected an array of 2 to {} node positions [[x, y, z], ...], got {}",
                        kMaxFiberNodes,
                        array ? fmt::format("an array of {}", array->size())
                              : detail::describeType(*nodesNode)));
        readRadii(table, 2);  // still check the rest of the table
        return std::nullopt;
    }
    if (!budget.reserve(table, double(array->size()))) return std::nullopt;
    bool ok = true;
    for (std::size_t i = 0; i < array->size(); ++i) {
        const std::string path = fmt::format("{}[{}]", table.pathOf("nodes"), i);
        const auto p = values.vec3(*array->get(i), path, NumberRule::any("m"));
        if (!p) {
            ok = false;
            continue;
        }
        if (!fiber.restNodes.empty() && ok && glm::length(*p - fiber.restNodes.back()) <= 0.0) {
            values.sink().error(
                array->get(i)->source(), path,
                fmt::format("the same point as nodes[{}]: segment {} would have zero "
                            "length; consecutive nodes must differ",
                            i - 1, i));
            ok = false;
        }
        fiber.restNodes.push_back(p.value_or(Vec3{}));
    }
    auto radii = readRadii(table, static_cast<int>(array->size()));
    if (!ok || !radii) return std::nullopt;
    fiber.radii = std::move(*radii);
    // What World would refuse (a segment that overflows to infinity, a radius profile that
    // underflows to 0) is refused here, at the table.
    if (const std::string problem = validate(fiber); !problem.empty()) {
        values.sink().error(table.table().source(), table.path(), problem);
        return std::nullopt;
    }
    return fiber;
}

/// A generator's fibers must be usable too: rounding can collapse a segment (a grid at z = 1e306
/// has nodes 5 m apart that are the same double). Reports the first problem at the table, and
/// drops what the table added.
bool validateNewFibers(TableReader& table, WorldDesc& world, std::size_t first) {
    for (std::size_t f = first; f < world.fibers.size(); ++f) {
        if (const std::string problem = validate(world.fibers[f]); !problem.empty()) {
            table.values().sink().error(
                table.table().source(), table.path(),
                fmt::format("fiber {} of this table: {}", f - first, problem));
            world.fibers.resize(first);
            return false;
        }
    }
    return true;
}

/// The array of two under `key`, or nullptr (after an error saying `what` was expected).
const toml::array* pairAt(TableReader& table, std::string_view key, const char* what) {
    const toml::node* node = table.find(key);
    if (node == nullptr) return nullptr;
    const auto* a = node->as_array();
    if (a == nullptr || a->size() != 2) {
        table.values().sink().error(
            node->source(), table.pathOf(key),
            fmt::format("expected {}, got {}", what, detail::describeType(*node)));
        return nullptr;
    }
    return a;
}

/// `[x, y]` of two numbers with a rule.
std::optional<std::array<double, 2>> readPair(TableReader& table, std::string_view key,
                                              const NumberRule& rule, const char* what) {
    const toml::array* a = pairAt(table, key, what);
    if (a == nullptr) return std::nullopt;
    const auto x = table.values().number(*a->get(0), table.pathOf(key) + "[0]", rule);
    const auto y = table.values().number(*a->get(1), table.pathOf(key) + "[1]", rule);
    if (!x || !y) return std::nullopt;
    return std::array<double, 2>{*x, *y};
}

/// `[nx, ny]` of two integers in [min, max]: a fraction is an error, never truncated.
std::optional<std::array<long long, 2>> readIntegerPair(TableReader& table, std::string_view key,
                                                        long long min, long long max,
                                                        const char* what) {
    const toml::array* a = pairAt(table, key, what);
    if (a == nullptr) return std::nullopt;
    const auto x = table.values().integer(*a->get(0), table.pathOf(key) + "[0]", min, max);
    const auto y = table.values().integer(*a->get(1), table.pathOf(key) + "[1]", min, max);
    if (!x || !y) return std::nullopt;
    return std::array<long long, 2>{*x, *y};
}

bool readFiberGrid(TableReader& table, WorldDesc& world, NodeBudget& budget) {
    ValueReader& values = table.values();
    builders::FiberGrid grid;
    const bool hasCount = table.require("count", "[nx, ny], fibers along x and y") != nullptr;
    const bool hasSpacing = table.require("spacing", "[sx, sy], m") != nullptr;
    const auto count = readIntegerPair(table, "count", 1, 100000, "[nx, ny]");
    const auto spacing = readPair(table, "spacing", NumberRule::positive("m"), "[sx, sy] (m)");
    const bool ok = hasCount && hasSpacing && count && spacing;
    if (ok) {
        grid.countX = static_cast<int>((*count)[0]);
        grid.countY = static_cast<int>((*count)[1]);
        grid.spacingX = (*spacing)[0];
        grid.spacingY = (*spacing)[1];
    }
    grid.center = table.vec3("center", NumberRule::any("m")).value_or(Vec3{0, 0, 0});
    const auto nodeCount = table.integer("node_count", 10, 2, kMaxFiberNodes);
    const toml::node* lengthNode = table.require("segment_length", "m");
    const auto length = lengthNode ? values.number(*lengthNode, table.pathOf("segment_length"),
                                                   NumberRule::positive("m"))
                                   : std::nullopt;
    FiberDesc material;
    readMaterial(table, material);
    auto radii = readRadii(table, static_cast<int>(nodeCount.value_or(2)));
    if (!ok || !nodeCount || !length || !radii) return false;
    if (!budget.reserve(table, double(grid.countX) * grid.countY * double(*nodeCount)))
        return false;
    grid.nodeCount = static_cast<int>(*nodeCount);
    grid.segmentLength = *length;
    grid.radii = std::move(*radii);
    grid.stiffness = material.stiffness;
    grid.exponent = material.exponent;
    grid.density = material.density;
    grid.youngModulus = material.youngModulus;
    grid.thickness = material.thickness;
    grid.breakingForce = material.breakingForce;
    const std::size_t first = world.fibers.size();
    builders::addFiberGrid(world, grid);
    return validateNewFibers(table, world, first);
}

// ---- anemones and seagrass ------------------------------------------------------------------

/// Height of the ground at (x, y): the terrain's, or 0 without one.
double groundAt(const WorldDesc& world, double x, double y) {
    return world.obstacles.terrain ? world.obstacles.terrain->heightAt(x, y) : 0.0;
}

void readTerrain(TableReader& t, WorldDesc& world) {
    const std::size_t errorsBefore = t.values().sink().errorCount();
    TerrainParams p;
    if (const auto size = readPair(t, "size", NumberRule::positive("m"), "[x, y] (m)")) {
        p.sizeX = (*size)[0];
        p.sizeY = (*size)[1];
    }
    if (const auto center = readPair(t, "center", NumberRule::any("m"), "[x, y] (m)"))
        p.center = {(*center)[0], (*center)[1]};
    p.cellSize = t.number("cell_size", p.cellSize, NumberRule::positive("m"));
    p.amplitude = t.number("amplitude", p.amplitude, NumberRule::nonNegative("m"));
    p.wavelength = t.number("wavelength", p.wavelength, NumberRule::positive("m"));
    p.octaves = static_cast<int>(t.integer("octaves", p.octaves, 1, 12).value_or(p.octaves));
    p.persistence = t.number("persistence", p.persistence, NumberRule::between(0.0, 1.0, ""));
    p.baseHeight = t.number("base_height", p.baseHeight, NumberRule::any("m"));
    p.seed = static_cast<std::uint32_t>(t.integer("seed", 1, 0, 0xffffffffLL).value_or(1));
    const std::array<double, 2> counts = terrainSampleCounts(p);
    const double samples = counts[0] * counts[1];
    if (samples > 1e8) {
        t.values().sink().error(
            t.table().source(), t.pathOf("cell_size"),
            fmt::format(
                "{:.3g} height samples is more than the 1e8 allowed; use a larger cell_size",
                samples));
        return;
    }
    // A table with an error is refused with the scene: sampling the rest of it (a rejected size
    // falls back to the default, and with a fine cell_size that is millions of samples) would
    // only delay the report, by a minute under the sanitizers.
    if (t.values().sink().errorCount() > errorsBefore) return;
    world.obstacles.terrain = makePerlinTerrain(p);
}

void readRock(TableReader& t, WorldDesc& world) {
    Rock rock;
    const bool hasPosition = t.require("position", "[x, y, z], m; z above the ground") != nullptr;
    const auto position = t.vec3("position", NumberRule::any("m"));
    rock.radius = t.number("radius", rock.radius, NumberRule::positive("m"));
    rock.roughness = t.number("roughness", rock.roughness, NumberRule::between(0.0, 0.9, ""));
    rock.frequency = t.number("frequency", rock.frequency, NumberRule::positive(""));
    rock.seed = static_cast<std::uint32_t>(t.integer("seed", 1, 0, 0xffffffffLL).value_or(1));
    if (!hasPosition || !position) return;
    rock.center = *position + Vec3{0, 0, groundAt(world, position->x, position->y)};
    world.obstacles.rocks.push_back(rock);
}

bool readAnemone(TableReader& table, WorldDesc& world, NodeBudget& budget) {
    ValueReader& values = table.values();
    const toml::node* speciesNode = table.require("species", "a species preset");
    std::vector<std::string> names;
    for (const model::AnemoneSpecies& s : model::anemoneSpecies()) names.push_back(s.name);
    // A plain index and a flag, not the optional: GCC 12 reports the optional's payload as
    // maybe-uninitialised past the has-value test (a false positive, GCC bug 105562).
    const std::optional<std::size_t> chosen =
        speciesNode ? values.choice(*speciesNode, table.pathOf("species"), names) : std::nullopt;
    const bool knownSpecies = chosen.has_value();
    const std::size_t index = chosen.value_or(0);
    model::AnemonePlacement placement;
    std::size_t plannedAnemones = 1;  // the most the table can make, known before it makes any
    placement.scale = table.number("scale", 1.0, NumberRule::between(0.0, 100.0, "", true));
    placement.yaw = table.number("yaw", 0.0, NumberRule::any("rad"));
    placement.seed = static_cast<std::uint64_t>(table.integer("seed", 1, 0, 1LL << 62).value_or(1));
    placement.tentacleCount =
        static_cast<int>(table.integer("tentacle_count", -1, -1, kMaxTentacles).value_or(-1));
    if (table.find("arrangement") != nullptr) {
        placement.arrangement =
            table.enumeration("arrangement", model::TentacleArrangement::Cycles);
    }
    const auto position = table.vec3("position", NumberRule::any("m"));
    std::vector<Vec3> positions;
    std::optional<model::ScatterParams> scatter;  // placed once the budget allows it
    bool onGround = false;                        // scattered positions already stand on the ground
    const toml::node* scatterNode = table.find("scatter");
    if (scatterNode && (position || table.find("grid"))) {
        values.sink().error(scatterNode->source(), table.pathOf("scatter"),
                            "give one of 'position', 'grid' and 'scatter'");
        return false;
    }
    if (scatterNode) {
        const auto* scatterTable = scatterNode->as_table();
        if (scatterTable == nullptr) {
            values.sink().error(
                scatterNode->source(), table.pathOf("scatter"),
                "expected a table { count, size = [x, y], center = [x, y, z], spacing, seed }");
            return false;
        }
        TableReader sc(values, *scatterTable, table.pathOf("scatter"));
        model::ScatterParams params;
        const bool hasCount = sc.require("count", "how many anemones") != nullptr;
        params.count = static_cast<int>(sc.integer("count", 1, 1, 100000).value_or(1));
        const bool hasSize = sc.require("size", "[x, y], m") != nullptr;
        const auto size = readPair(sc, "size", NumberRule::positive("m"), "[x, y] (m)");
        params.center = sc.vec3("center", NumberRule::any("m")).value_or(params.center);
        params.spacing = sc.number("spacing", params.spacing, NumberRule::nonNegative("m"));
        params.seed = static_cast<std::uint64_t>(sc.integer("seed", 1, 0, 1LL << 62).value_or(1));
        if (!hasCount || !hasSize || !size) return false;
        plannedAnemones = std::size_t(params.count);
        params.sizeX = (*size)[0];
        params.sizeY = (*size)[1];
        params.ground = &world.obstacles;
        if (knownSpecies)
            params.clearance = model::anemoneSpecies()[index].footRadius * placement.scale;
        scatter = params;
        onGround = true;
    } else if (const toml::node* gridNode = table.find("grid")) {
        if (position) {
            values.sink().error(gridNode->source(), table.pathOf("grid"),
                                "give either 'position' or 'grid', not both");
            return false;
        }
        const auto* gridTable = gridNode->as_table();
        if (gridTable == nullptr) {
            values.sink().error(
                gridNode->source(), table.pathOf("grid"),
                "expected a table { count = [nx, ny], spacing = [sx, sy], center = [x, y, z] }");
            return false;
        }
        TableReader grid(values, *gridTable, table.pathOf("grid"));
        const bool hasCount = grid.require("count", "[nx, ny]") != nullptr;
        const bool hasSpacing = grid.require("spacing", "[sx, sy], m") != nullptr;
        const auto count = readIntegerPair(grid, "count", 1, 1000, "[nx, ny]");
        const auto spacing = readPair(grid, "spacing", NumberRule::positive("m"), "[sx, sy] (m)");
        const Vec3 center = grid.vec3("center", NumberRule::any("m")).value_or(Vec3{0, 0, 0});
        if (!hasCount || !hasSpacing || !count || !spacing) return false;
        const int nx = static_cast<int>((*count)[0]), ny = static_cast<int>((*count)[1]);
        plannedAnemones = std::size_t(nx) * std::size_t(ny);
        for (int ix = 0; ix < nx; ++ix) {
            for (int iy = 0; iy < ny; ++iy) {
                positions.push_back(center + Vec3{(ix - 0.5 * (nx - 1)) * (*spacing)[0],
                                                  (iy - 0.5 * (ny - 1)) * (*spacing)[1], 0.0});
            }
        }
    } else if (position) {
        positions.push_back(*position);
    } else {
        values.sink().error(table.table().source(), table.pathOf("position"),
                            "missing required key 'position' ([x, y, z], m) or 'grid'");
        return false;
    }
    if (!knownSpecies) return false;
    model::AnemoneSpecies species = model::anemoneSpecies()[index];
    species.tentacleStiffness = table.number("tentacle_stiffness", species.tentacleStiffness,
                                             NumberRule::positive("N/m^(n+1)"));
    species.footStiffness =
        table.number("foot_stiffness", species.footStiffness, NumberRule::positive("N/m^(n+1)"));
    species.tentacleYoungModulus = table.number(
        "tentacle_young_modulus", species.tentacleYoungModulus, NumberRule::positive("Pa"));
    species.footYoungModulus =
        table.number("foot_young_modulus", species.footYoungModulus, NumberRule::positive("Pa"));
    // One anemone, built aside, tells how many nodes each of this table's will have (tentacle
    // lengths vary, so the estimate has a margin; the actual count is settled afterwards).
    WorldDesc sample;
    model::addAnemone(sample, species, placement);
    std::size_t sampleNodes = 0;
    for (const FiberDesc& f : sample.fibers) sampleNodes += f.restNodes.size();
    const double estimate = 1.1 * double(sampleNodes) * double(plannedAnemones);
    if (!budget.reserve(table, estimate)) return false;
    if (scatter) positions = model::scatterOnGround(*scatter);
    const std::size_t first = world.fibers.size();
    for (std::size_t k = 0; k < positions.size(); ++k) {
        model::AnemonePlacement p = placement;
        p.position = positions[k] +
                     Vec3{0, 0, onGround ? 0.0 : groundAt(world, positions[k].x, positions[k].y)};
        p.seed = placement.seed + k;
        model::addAnemone(world, species, p);
    }
    std::size_t made = 0;
    for (std::size_t f = first; f < world.fibers.size(); ++f)
        made += world.fibers[f].restNodes.size();
    if (!budget.settle(table, static_cast<std::size_t>(estimate), made)) {
        world.fibers.resize(first);
        return false;
    }
    return validateNewFibers(table, world, first);
}

bool readSeagrass(TableReader& table, WorldDesc& world, NodeBudget& budget) {
    model::SeagrassParams grass;
    model::MeadowParams meadow;
    meadow.center = table.vec3("center", NumberRule::any("m")).value_or(meadow.center);
    const bool hasSize = table.require("size", "[x, y], m") != nullptr;
    const auto size = readPair(table, "size", NumberRule::positive("m"), "[x, y] (m)");
    meadow.shootsPerSquareMetre = table.number("shoot_density", meadow.shootsPerSquareMetre,
                                               NumberRule::between(0.0, 1e5, "1/m^2", true));
    meadow.seed = static_cast<std::uint64_t>(table.integer("seed", 1, 0, 1LL << 62).value_or(1));
    grass.bladeLength = table.number("blade_length", grass.bladeLength, NumberRule::positive("m"));
    grass.bladeLengthJitter = table.number("blade_length_jitter", grass.bladeLengthJitter,
                                           NumberRule::between(0.0, 0.9, ""));
    grass.bladeWidth = table.number("blade_width", grass.bladeWidth, NumberRule::positive("m"));
    grass.bladeNodes = static_cast<int>(
        table.integer("blade_nodes", grass.bladeNodes, 2, 1000).value_or(grass.bladeNodes));
    grass.bladesPerShoot =
        static_cast<int>(table.integer("blades_per_shoot", grass.bladesPerShoot, 1, 64)
                             .value_or(grass.bladesPerShoot));
    grass.stiffness = table.number("stiffness", grass.stiffness, NumberRule::positive("N/m^(n+1)"));
    grass.exponent =
        table.number("exponent", grass.exponent, NumberRule::between(0.0, kMaxExponent, ""));
    grass.density = table.number("material_density", grass.density, NumberRule::positive("kg/m^3"));
    grass.youngModulus =
        table.number("young_modulus", grass.youngModulus, NumberRule::positive("Pa"));
    grass.bladeThickness =
        table.number("blade_thickness", grass.bladeThickness, NumberRule::positive("m"));
    grass.spread = table.number("spread", grass.spread, NumberRule::between(0.0, 1.5, "rad"));
    if (!hasSize || !size) return false;
    meadow.ground = &world.obstacles;
    meadow.sizeX = (*size)[0];
    meadow.sizeY = (*size)[1];
    const std::array<double, 2> shoots = model::meadowShootCounts(meadow);
    if (!budget.reserve(table, shoots[0] * shoots[1] * grass.bladesPerShoot * grass.bladeNodes))
        return false;
    const std::size_t first = world.fibers.size();
    model::addSeagrassMeadow(world, grass, meadow);
    return validateNewFibers(table, world, first);
}

void readGuidedPlant(TableReader& t, WorldDesc& world, NodeBudget& budget) {
    model::GuidedPlantParams p;
    p.center = t.vec3("center", NumberRule::any("m")).value_or(p.center);
    p.center.z += groundAt(world, p.center.x, p.center.y);
    p.radius = t.number("radius", p.radius, NumberRule::positive("m"));
    p.guides = static_cast<int>(t.integer("guides", p.guides, 1, 100000).value_or(p.guides));
    p.interpolated = static_cast<int>(
        t.integer("interpolated", p.interpolated, 0, 1000000).value_or(p.interpolated));
    p.nodeCount =
        static_cast<int>(t.integer("node_count", p.nodeCount, 2, 1000).value_or(p.nodeCount));
    p.segmentLength = t.number("segment_length", p.segmentLength, NumberRule::positive("m"));
    p.fiberRadius = t.number("fiber_radius", p.fiberRadius, NumberRule::positive("m"));
    p.stiffness = t.number("stiffness", p.stiffness, NumberRule::positive("N/m^(n+1)"));
    p.exponent = t.number("exponent", p.exponent, NumberRule::between(0.0, kMaxExponent, ""));
    p.density = t.number("material_density", p.density, NumberRule::positive("kg/m^3"));
    p.youngModulus = t.number("young_modulus", p.youngModulus, NumberRule::positive("Pa"));
    p.lean = t.number("lean", p.lean, NumberRule::between(0.0, 1.5, "rad"));
    p.seed = static_cast<std::uint64_t>(t.integer("seed", 1, 0, 1LL << 62).value_or(1));
    if (!budget.reserve(t, (double(p.guides) + p.interpolated) * p.nodeCount)) return;
    const std::size_t first = world.fibers.size();
    model::addGuidedPlant(world, p);
    validateNewFibers(t, world, first);
}

/// `[[import]]`: hand-modelled skeletons from an OBJ (polylines) or glTF (a skin's joints) file,
/// a path relative to the scene file, read through readInputFile's rules.
void readImport(TableReader& table, WorldDesc& world, Loading& loading) {
    ValueReader& values = table.values();
    const toml::node* fileNode =
        table.require("file", "an .obj or .gltf/.glb file, relative to the scene");
    const auto file = fileNode ? values.string(*fileNode, table.pathOf("file")) : std::nullopt;
    const toml::node* radiusNode = table.find("radius");
    // A plain profile and a flag, not the optional (GCC bug 105562, as in readAnemone).
    const std::optional<RadiusProfile> readProfile =
        radiusNode ? readRadiusProfile(table, *radiusNode) : std::nullopt;
    const bool hasProfile = readProfile.has_value();
    const RadiusProfile profile = readProfile.value_or(RadiusProfile{});
    FiberDesc material;
    readMaterial(table, material);
    const Vec3 offset = table.vec3("offset", NumberRule::any("m")).value_or(Vec3{0, 0, 0});
    const double scale = table.number("scale", 1.0, NumberRule::positive(""));
    if (!file || (radiusNode && !hasProfile)) return;
    const std::filesystem::path path = loading.folder / *file;
    const std::string extension = path.extension().string();
    if (extension != ".obj" && extension != ".gltf" && extension != ".glb") {
        values.sink().error(
            fileNode->source(), table.pathOf("file"),
            fmt::format("\"{}\": unknown kind of file; expected .obj, .gltf or .glb", *file));
        return;
    }
    const bool anywhere = loading.options.allowOutsideFiles;
    std::string error;
    const auto bytes =
        detail::readInputFile(path, {kMaxSceneFileBytes, anywhere, loading.folder}, error);
    detail::ImportLimits limits;
    limits.maxNodesPerChain = kMaxNodesPerFiber;
    limits.maxNodes = loading.nodes.remaining();
    limits.buffers = {kMaxImportBufferBytes, anywhere, path.parent_path(), &loading.sources};
    const std::optional<std::vector<detail::ImportedChain>> chains =
        !bytes                ? std::nullopt
        : extension == ".obj" ? detail::importObjPolylines(*bytes, limits, error)
                              : detail::importGltfSkin(*bytes, extension == ".glb",
                                                       path.parent_path(), limits, error);
    if (!chains) {
        values.sink().error(fileNode->source(), table.pathOf("file"),
                            fmt::format("\"{}\": {}", *file, error));
        return;
    }
    loading.sources.push_back(path);
    std::size_t nodes = 0;
    for (const detail::ImportedChain& chain : *chains) nodes += chain.nodes.size();
    if (!loading.nodes.reserve(table, double(nodes))) return;
    const FiberId first = static_cast<FiberId>(world.fibers.size());
    std::vector<int> fiberOfChain(chains->size(), -1);
    for (std::size_t c = 0; c < chains->size(); ++c) {
        const detail::ImportedChain& chain = (*chains)[c];
        if (chain.nodes.size() < 2) continue;
        FiberDesc fiber = material;
        for (const Vec3& p : chain.nodes) fiber.restNodes.push_back(offset + scale * p);
        if (!chain.radii.empty() && !hasProfile) {
            for (double r : chain.radii) fiber.radii.push_back(scale * r);
        } else if (hasProfile) {
            fiber.radii = profile.radii(static_cast<int>(chain.nodes.size()));
        } else {
            values.sink().error(
                table.table().source(), table.pathOf("radius"),
                fmt::format("{} gives no radii for chain {}: add a 'radius' profile", *file, c));
            return;
        }
        if (chain.parentChain >= 0 &&
            fiberOfChain[static_cast<std::size_t>(chain.parentChain)] >= 0) {
            fiber.anchorFiber = fiberOfChain[static_cast<std::size_t>(chain.parentChain)];
            fiber.anchorNode = chain.parentNode;
        }
        if (const std::string problem = validate(fiber); !problem.empty()) {
            values.sink().error(fileNode->source(), table.pathOf("file"),
                                fmt::format("{}: chain {}: {}", *file, c, problem));
            world.fibers.resize(first);
            return;
        }
        fiberOfChain[c] = static_cast<int>(world.fibers.size());
        world.fibers.push_back(std::move(fiber));
    }
}

// ---- singularities and carriers -------------------------------------------------------------

std::optional<Carrier> readCarrier(TableReader& table) {
    Carrier c;
    const auto name = table.require("name", "a name singularities refer to") ? table.string("name")
                                                                             : std::nullopt;
    const bool hasPath = table.require("path", "{ keys = [[t, x, y, z], ...] }, m") != nullptr;
    const auto path = readTrack<Vec3>(table, "path", NumberRule::any("m"));
    c.up = table.vec3("up", NumberRule::any(""), true).value_or(Vec3{0, 0, 1});
    c.look.length = table.number("length", c.look.length, NumberRule::between(0.0, 1e6, "m"));
    const auto colour = [&](std::string_view key, Colour fallback) {
        const auto c3 = table.vec3(key, NumberRule::between(0.0, 1.0, ""));
        return c3 ? Colour{float(c3->x), float(c3->y), float(c3->z)} : fallback;
    };
    c.look.bodyColour = colour("colour", c.look.bodyColour);
    c.look.finColour = colour("fin_colour", c.look.finColour);
    if (!name || !hasPath || !path) return std::nullopt;
    c.name = *name;
    c.path = *path;
    return c;
}

bool readWaves(TableReader& table, Singularity& s) {
    const toml::node* node = table.find("waves");
    if (node == nullptr) return true;
    ValueReader& values = table.values();
    const auto* array = node->as_array();
    if (array == nullptr) {
        values.sink().error(
            node->source(), table.pathOf("waves"),
            fmt::format("expected an array of wave tables [{{ amplitude = ..., wavelength = ..., "
                        "period = ... }}], got {}",
                        detail::describeType(*node)));
        return false;
    }
    bool ok = true;
    for (std::size_t k = 0; k < array->size(); ++k) {
        const std::string path = fmt::format("{}[{}]", table.pathOf("waves"), k);
        const auto* waveTable = array->get(k)->as_table();
        if (waveTable == nullptr) {
            values.sink().error(
                array->get(k)->source(), path,
                fmt::format("expected a wave table, got {}", detail::describeType(*array->get(k))));
            ok = false;
            continue;
        }
        TableReader w(values, *waveTable, path);
        Wave wave;
        const toml::node* amp = w.require("amplitude", "m/s");
        const auto amplitude =
            amp ? values.number(*amp, w.pathOf("amplitude"), NumberRule::any("m/s")) : std::nullopt;
        wave.wavelength = w.number("wavelength", 0.0, NumberRule::nonNegative("m"));
        wave.period = w.number("period", 0.0, NumberRule::nonNegative("s"));
        wave.direction = w.vec3("direction", NumberRule::any(""), true).value_or(Vec3{1, 0, 0});
        wave.phase = w.number("phase", 0.0, NumberRule::any("rad"));
        if (!amplitude) {
            ok = false;
            continue;
        }
        wave.amplitude = *amplitude;
        s.waves.push_back(wave);
    }
    return ok;
}

/// The carriers read so far, by name (a scene may have tens of thousands: no search is linear).
struct CarrierNames {
    std::vector<std::string> inOrder;
    std::unordered_map<std::string, int> index;
};

std::optional<Singularity> readSingularity(TableReader& table, const CarrierNames& carriers,
                                           std::size_t index) {
    ValueReader& values = table.values();
    Singularity s;
    const toml::node* kindNode = table.require("kind", choiceList<SingularityKind>());
    const auto kind = kindNode ? values.choice(*kindNode, table.pathOf("kind"),
                                               enumNameStrings<SingularityKind>())
                               : std::nullopt;
    if (!kind) {
        table.acceptAllKeys();
        return std::nullopt;
    }
    s.kind = static_cast<SingularityKind>(*kind);
    s.name = table.string("name").value_or(fmt::format("{}{}", nameOf(s.kind), index));
    bool ok = true;

    const bool directional = s.kind == SingularityKind::Directional;
    const toml::node* carrierNode = table.find("carrier");
    if (carrierNode) {
        const auto name = values.string(*carrierNode, table.pathOf("carrier"));
        if (name) {
            const auto it = carriers.index.find(*name);
            if (directional) {
                values.sink().error(carrierNode->source(), table.pathOf("carrier"),
                                    "a directional field is global and cannot ride on a carrier");
                ok = false;
            } else if (it == carriers.index.end()) {
                const std::string guess =
                    values.sink().full() ? "" : detail::closestName(*name, carriers.inOrder);
                values.sink().error(
                    carrierNode->source(), table.pathOf("carrier"),
                    fmt::format(
                        "no carrier named \"{}\"{}; define it in a [[carrier]] table", *name,
                        guess.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", guess)));
                ok = false;
            } else {
                s.carrier = it->second;
            }
        } else {
            ok = false;
        }
    }

    const char* phiUnit = directional ? "m/s" : "m^3/s";
    if (!table.require("phi", phiUnit)) ok = false;
    auto phi = readTrack<double>(table, "phi", NumberRule::any(phiUnit));
    if (!phi)
        ok = false;
    else
        s.phi = *phi;

    if (directional) {
        if (!table.require("direction", "[x, y, z], the current's direction")) ok = false;
        auto direction = readTrack<Vec3>(table, "direction", NumberRule::any(""), true);
        if (!direction)
            ok = false;
        else
            s.axis = *direction;
        ok = readWaves(table, s) && ok;
        if (const toml::node* altitude = table.find("altitude")) {
            if (const auto* t = altitude->as_table()) {
                TableReader a(values, *t, table.pathOf("altitude"));
                s.altitude.reference = a.number("reference", 0.0, NumberRule::any("m"));
                s.altitude.gain = a.number("gain", 0.0, NumberRule::any("1/m"));
            } else {
                values.sink().error(altitude->source(), table.pathOf("altitude"),
                                    "expected a table { reference = z0, gain = g }");
                ok = false;
            }
        }
        if (const toml::node* sway = table.find("sway")) {
            if (const auto* t = sway->as_table()) {
                TableReader w(values, *t, table.pathOf("sway"));
                s.sway.axis = w.vec3("axis", NumberRule::any(""), true).value_or(Vec3{0, 0, 1});
                s.sway.amplitude = w.number("amplitude", 0.0, NumberRule::any("rad"));
                s.sway.period = w.number("period", 0.0, NumberRule::nonNegative("s"));
                s.sway.phase = w.number("phase", 0.0, NumberRule::any("rad"));
            } else {
                values.sink().error(sway->source(), table.pathOf("sway"),
                                    "expected a table { axis, amplitude, period, phase }");
                ok = false;
            }
        }
        if (!ok) return std::nullopt;
        return s;
    }

    // Local kinds.
    // With a carrier (even a misnamed one) the position is an offset that defaults to its centre.
    if (carrierNode == nullptr && !table.require("position", "[x, y, z] or a track, m")) ok = false;
    if (table.find("position")) {
        auto position = readTrack<Vec3>(table, "position", NumberRule::any("m"));
        if (!position)
            ok = false;
        else
            s.center = *position;
    }
    if (table.find("phi_max")) {
        auto phiMax = readTrack<double>(table, "phi_max", NumberRule::positive("m/s"));
        if (!phiMax)
            ok = false;
        else
            s.phiMax = *phiMax;
    }
    if (s.kind == SingularityKind::Whirlwind && table.find("axis")) {
        auto axis = readTrack<Vec3>(table, "axis", NumberRule::any(""), true);
        if (!axis)
            ok = false;
        else
            s.axis = *axis;
    }
    if (!ok) return std::nullopt;
    return s;
}

// ---- the document -----------------------------------------------------------------------------

/// Calls `read` for every table of an array of tables `[[key]]`.
template <class Read>
void forEachTable(TableReader& root, std::string_view key, Read&& read) {
    const toml::node* node = root.find(key);
    if (node == nullptr) return;
    const auto* array = node->as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
        root.values().sink().error(
            node->source(), std::string(key),
            fmt::format("expected an array of tables: write each as [[{}]]", key));
        return;
    }
    for (std::size_t i = 0; i < array->size(); ++i) {
        TableReader table(root.values(), *array->get(i)->as_table(), fmt::format("{}[{}]", key, i));
        read(table, i);
    }
}

/// The optional single table `[key]`.
template <class Read>
void withTable(TableReader& root, std::string_view key, Read&& read) {
    const toml::node* node = root.find(key);
    if (node == nullptr) return;
    const auto* table = node->as_table();
    if (table == nullptr) {
        root.values().sink().error(node->source(), std::string(key),
                                   fmt::format("expected a table: write it as [{}]", key));
        return;
    }
    TableReader reader(root.values(), *table, std::string(key));
    read(reader);
}

// One setting of the table (anemone/settings.hpp), by its type; an absent key keeps the default.
template <class E>
requires std::is_enum_v<E>
void readSetting(TableReader& t, std::string_view key, E& value, AnyValue) {
    value = t.enumeration(key, value);
}
void readSetting(TableReader& t, std::string_view key, double& value, const SettingRange& range) {
    value = t.number(key, value, NumberRule::of(range));
}
void readSetting(TableReader& t, std::string_view key, int& value, const CountRange& range) {
    value = t.count(key, value, range);
}
void readSetting(TableReader& t, std::string_view key, Vec3& value, AnyValue any) {
    value = t.vec3(key, NumberRule::any(any.unit)).value_or(value);
}

// [solver], [fluid] and [seabed]: every saved setting of the table, and the one rule between
// two of them.
void readSettings(TableReader& root, WorldSettings& settings) {
    for (const std::string_view section : kSettingSections) {
        withTable(root, section, [&](TableReader& t) {
            forEachSetting(settings, [&](const SettingInfo& info, auto& member, const auto& range) {
                if (info.section == section && info.saved) readSetting(t, info.key, member, range);
            });
            if (section != "seabed") return;
            if (const std::string conflict = settingsConflict(settings); !conflict.empty()) {
                const toml::node* key = t.find("roughness");
                root.values().sink().error(key ? key->source() : t.table().source(),
                                           t.pathOf("roughness"),
                                           conflict.substr(conflict.find(':') + 2));
            }
        });
    }
}

/// A canopy's columns (CanopySettings::columnSize over the terrain) that the memory budget does not
/// hold: an error at the column size, and no shelter, so that nothing builds it.
void refuseCanopyOverBudget(TableReader& root, WorldDesc& world, std::uint64_t memoryBudget) {
    CanopySettings& canopy = world.settings.canopy;
    if (!hasCanopy(world.settings, world.obstacles)) return;
    const double columns = detail::canopyColumnCount(*world.obstacles.terrain, canopy);
    const double bytes = columns * double(kCanopyBytesPerColumn);
    if (columns <= double(kMaxCanopyColumns) && bytes <= double(memoryBudget)) return;
    const std::string message = fmt::format(
        "a canopy of {:g} m columns over this terrain has {:.4g} of them ({}); make column_size "
        "larger, or the shelter \"none\"",
        canopy.columnSize, columns,
        columns > double(kMaxCanopyColumns)
            ? fmt::format("more than the {} a canopy may have", kMaxCanopyColumns)
            : fmt::format("{:.4g} MiB, more than the memory budget of {} MiB", bytes / 1048576.0,
                          memoryBudget >> 20));
    withTable(root, "canopy", [&](TableReader& t) {
        const toml::node* key = t.find("column_size");
        root.values().sink().error(key ? key->source() : t.table().source(),
                                   t.pathOf("column_size"), message);
    });
    if (!root.table().contains("canopy"))
        root.values().sink().error(root.table().source(), "canopy", message);
    canopy.shelter = CanopyShelter::None;
}

Scene readScene(TableReader& root, std::string_view fileName, const SceneLoadOptions& options) {
    Scene scene;
    scene.name = std::filesystem::path(fileName).stem().string();
    ValueReader& values = root.values();
    withTable(root, "scene", [&](TableReader& t) {
        scene.name = t.string("name").value_or(scene.name);
        scene.description = t.string("description").value_or("");
        scene.duration = t.number("duration", 10.0, NumberRule::between(0.0, 1e6, "s"));
    });
    withTable(root, "camera", [&](TableReader& t) {
        SceneCamera camera;
        if (auto p = readTrack<Vec3>(t, "position", NumberRule::any("m"))) camera.position = *p;
        if (auto p = readTrack<Vec3>(t, "target", NumberRule::any("m"))) camera.target = *p;
        camera.fovDegrees =
            t.number("fov", camera.fovDegrees, NumberRule::between(1.0, 170.0, "degrees"));
        scene.camera = std::move(camera);
    });
    WorldSettings& settings = scene.world.settings;
    readSettings(root, settings);
    const std::uint64_t memoryBudget =
        options.memoryBudget > 0 ? options.memoryBudget : defaultMemoryBudget();
    NodeBudget nodes(memoryBudget, settings.solver.precision);
    Loading loading{options, std::filesystem::path(fileName).parent_path(), nodes, scene.sources};
    // The ground first: anemones, meadows and rocks stand on it.
    withTable(root, "terrain", [&](TableReader& t) { readTerrain(t, scene.world); });
    forEachTable(root, "rock", [&](TableReader& t, std::size_t) { readRock(t, scene.world); });
    forEachTable(root, "fiber", [&](TableReader& t, std::size_t) {
        if (auto fiber = readFiber(t, nodes)) scene.world.fibers.push_back(std::move(*fiber));
    });
    forEachTable(root, "fiber_grid",
                 [&](TableReader& t, std::size_t) { readFiberGrid(t, scene.world, nodes); });
    forEachTable(root, "anemone",
                 [&](TableReader& t, std::size_t) { readAnemone(t, scene.world, nodes); });
    forEachTable(root, "seagrass",
                 [&](TableReader& t, std::size_t) { readSeagrass(t, scene.world, nodes); });
    forEachTable(root, "import",
                 [&](TableReader& t, std::size_t) { readImport(t, scene.world, loading); });
    forEachTable(root, "guided_plant",
                 [&](TableReader& t, std::size_t) { readGuidedPlant(t, scene.world, nodes); });
    CarrierNames carriers;
    forEachTable(root, "carrier", [&](TableReader& t, std::size_t) {
        auto carrier = readCarrier(t);
        if (!carrier) return;
        const int index = static_cast<int>(scene.world.field.carriers.size());
        if (!carriers.index.emplace(carrier->name, index).second) {
            values.sink().error(
                t.table().source(), t.pathOf("name"),
                fmt::format("a carrier named \"{}\" exists already; names must be unique",
                            carrier->name));
            return;
        }
        carriers.inOrder.push_back(carrier->name);
        scene.world.field.carriers.push_back(std::move(*carrier));
    });
    forEachTable(root, "singularity", [&](TableReader& t, std::size_t i) {
        if (auto s = readSingularity(t, carriers, i)) {
            scene.world.field.singularities.push_back(std::move(*s));
        }
    });
    refuseCanopyOverBudget(root, scene.world, memoryBudget);
    scene.world.field.seabed = seabedOf(scene.world);
    return scene;
}

}  // namespace

SceneLoadResult parseScene(std::string_view text, std::string_view fileName,
                           const SceneLoadOptions& options) {
    SceneLoadResult result;
    detail::DiagnosticSink sink{std::string(fileName), result.diagnostics};
    if (text.size() > kMaxSceneFileBytes) {
        sink.error({}, "",
                   fmt::format("the file is {} bytes; a scene file may have at most {} bytes",
                               text.size(), kMaxSceneFileBytes));
        return result;
    }
    // Before the TOML library, which recurses once per level of nesting.
    if (const auto deep = detail::findExcessiveNesting(text, kMaxSceneNesting)) {
        toml::source_region where;
        where.begin = {static_cast<toml::source_index>(deep->line),
                       static_cast<toml::source_index>(deep->column)};
        sink.error(where, "",
                   fmt::format("tables, dotted keys and arrays nest more than {} levels deep "
                               "here; a scene needs a few",
                               kMaxSceneNesting));
        return result;
    }
    toml::table document;
    try {
        document = toml::parse(text, fileName);
    } catch (const toml::parse_error& e) {
        sink.error(e.source(), "", fmt::format("not valid TOML: {}", e.description()));
        return result;
    }
    ValueReader values(sink);
    Scene scene;
    {
        TableReader root(values, document, "");
        scene = readScene(root, fileName, options);
    }
    if (sink.droppedCount() > 0) {  // said past the cap
        Diagnostic more;
        more.severity = result.hasErrors() || sink.errorCount() > 0 ? Diagnostic::Severity::Error
                                                                    : Diagnostic::Severity::Warning;
        more.file = std::string(fileName);
        more.message = fmt::format("{} more problems are not shown; fix the ones above first",
                                   sink.droppedCount());
        result.diagnostics.push_back(std::move(more));
    }
    if (sink.errorCount() == 0) result.scene = std::move(scene);
    return result;
}

SceneLoadResult loadSceneFile(const std::filesystem::path& path, const SceneLoadOptions& options) {
    std::string error;
    const auto text = detail::readInputFile(path, {kMaxSceneFileBytes, true, {}}, error);
    if (!text) {
        SceneLoadResult result;
        Diagnostic d;
        d.file = path.string();
        d.message = error;
        result.diagnostics.push_back(std::move(d));
        return result;
    }
    SceneLoadResult result = parseScene(*text, path.string(), options);
    if (result.scene) result.scene->sources.insert(result.scene->sources.begin(), path);
    return result;
}

}  // namespace anemone
