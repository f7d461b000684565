// The JavaScript API of the WebAssembly build (docs/web.md#the-javascript-api), through embind.
//
// A page loads a scene from TOML text and gets a Simulation, or the scene's diagnostics: the
// same located messages the command line prints, never an abort. A Simulation steps the world,
// exposes node positions, the skin and the transmitted moments as typed arrays that view the
// module's memory (no copy; a view is valid until the next call that may allocate, so a page
// asks for it again each frame), and takes the edits the viewer offers: drag a fish or a
// singularity, toggle Source and Hole, scale K, set n, the relaxation and the current.
#include <anemone/anemone.hpp>
#include <anemone/enum_names.hpp>
#include <anemone/marine_snow.hpp>
#include <anemone/scene.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <cmath>
#include <exception>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace anemone::web {
namespace {

using emscripten::val;

// What a page may ask for: the most a wasm32 heap can hold, less room for the page's own use.
constexpr std::uint64_t kMemoryBudget = 1536ull << 20;
// The most marine snow a page may ask for.
constexpr double kMaxSnowSpecks = 1e6;
// The paper's 8 vertices a ring.
constexpr int kRingVertices = 8;

// Views of the module's memory, no copy.
template <class T>
val view(const std::vector<T>& data) {
    return val(emscripten::typed_memory_view(data.size(), data.data()));
}
val view(const std::vector<glm::vec3>& data) {
    return val(emscripten::typed_memory_view(data.size() * 3,
                                             reinterpret_cast<const float*>(data.data())));
}
val view(const std::vector<Vec3>& data) {
    return val(emscripten::typed_memory_view(data.size() * 3,
                                             reinterpret_cast<const double*>(data.data())));
}

val vec3(Vec3 v) {
    val a = val::array();
    a.call<void>("push", v.x, v.y, v.z);
    return a;
}

// ---- the settings table (anemone/settings.hpp) as JavaScript --------------------------------
std::string rangeText(const SettingRange& r) {
    const auto number = [](double v) {
        if (std::isinf(v)) return std::string(v < 0 ? "-inf" : "inf");
        std::string t = std::to_string(v);
        t.erase(t.find_last_not_of('0') + 1);
        if (t.back() == '.') t.pop_back();
        return t;
    };
    return (r.minExclusive ? "(" : "[") + number(r.min) + ", " + number(r.max) + "]";
}

// One value from JavaScript as the setting's type, in its range; '' or why not.
template <class E>
requires std::is_enum_v<E> std::string assignSetting(E& member, AnyValue, const val& value,
                                                     const std::string& key) {
    const auto parsed = value.isString() ? parseName<E>(value.as<std::string>()) : std::nullopt;
    if (!parsed) return key + " must be " + choiceList<E>();
    member = *parsed;
    return {};
}
std::string assignSetting(double& member, const SettingRange& range, const val& value,
                          const std::string& key) {
    const double v = value.isNumber() ? value.as<double>() : std::nan("");
    if (!range.contains(v)) return key + " must be in " + rangeText(range);
    member = v;
    return {};
}
std::string assignSetting(int& member, const CountRange& range, const val& value,
                          const std::string& key) {
    const double v = value.isNumber() ? value.as<double>() : std::nan("");
    // In range as a double first: a cast of 1e300 to an integer would trap.
    if (!(v == std::floor(v)) || !(v >= double(range.min) && v <= double(range.max)))
        return key + " must be a whole number from " + std::to_string(range.min) + " to " +
               std::to_string(range.max);
    member = static_cast<int>(v);
    return {};
}
std::string assignSetting(Vec3& member, AnyValue, const val& value, const std::string& key) {
    if (!value.isArray() || value["length"].as<int>() != 3) return key + " must be [x, y, z]";
    Vec3 v;
    for (int a = 0; a < 3; ++a) {
        if (!value[a].isNumber()) return key + " must be [x, y, z]";
        v[a] = value[a].as<double>();
        if (!std::isfinite(v[a])) return key + ": the numbers must be finite";
    }
    member = v;
    return {};
}

val settingValue(const auto& value) {
    using Value = std::decay_t<decltype(value)>;
    if constexpr (std::is_enum_v<Value>) {
        return val(std::string(nameOf(value)));
    } else if constexpr (std::is_same_v<Value, Vec3>) {
        return vec3(value);
    } else {
        return val(value);
    }
}

// Every setting's row: section, key, doc, saved, default, and how it is edited ("choice" with
// its choices, "number" with its range and unit, "count", "vector").
val settingsTable() {
    val rows = val::array();
    const WorldSettings defaults;
    forEachSetting(defaults, [&](const SettingInfo& info, const auto& value, const auto& range) {
        using Value = std::decay_t<decltype(value)>;
        val row = val::object();
        row.set("section", std::string(info.section));
        row.set("key", std::string(info.key));
        row.set("doc", std::string(info.doc));
        row.set("saved", info.saved);
        row.set("default", settingValue(value));
        if constexpr (std::is_enum_v<Value>) {
            row.set("kind", std::string("choice"));
            val choices = val::array();
            for (const std::string_view name : enumNames<Value>())
                choices.call<void>("push", std::string(name));
            row.set("choices", choices);
        } else if constexpr (std::is_same_v<Value, Vec3>) {
            row.set("kind", std::string("vector"));
            row.set("unit", std::string(range.unit));
        } else if constexpr (std::is_same_v<Value, int>) {
            row.set("kind", std::string("count"));
            row.set("min", double(range.min));
            row.set("max", double(range.max));
        } else {
            row.set("kind", std::string("number"));
            row.set("min", range.min);
            row.set("max", range.max);
            row.set("minExclusive", range.minExclusive);
            row.set("unit", std::string(range.unit));
        }
        rows.call<void>("push", row);
    });
    return rows;
}

// A mesh's arrays copied into JS typed arrays: scenery is built once, so it is not worth a view.
val meshObject(const std::string& name, const scenery::ColouredMesh& mesh) {
    const auto floats = [](const std::vector<glm::vec3>& v) {
        return val::global("Float32Array").new_(view(v));
    };
    val m = val::object();
    m.set("name", name);
    m.set("positions", floats(mesh.positions));
    m.set("normals", floats(mesh.normals));
    m.set("colours", floats(mesh.colours));
    m.set("indices", val::global("Uint32Array").new_(view(mesh.indices)));
    return m;
}

val diagnosticObject(const Diagnostic& d) {
    val o = val::object();
    o.set("severity", std::string(d.severity == Diagnostic::Severity::Error ? "error" : "warning"));
    o.set("file", d.file);
    o.set("line", d.line);
    o.set("column", d.column);
    o.set("keyPath", d.keyPath);
    o.set("message", d.message);
    o.set("text", d.format());
    return o;
}

/// Throws a JavaScript Error carrying `message`: a C++ exception would reach JavaScript as a bare
/// number (a pointer), with nothing to read.
[[noreturn]] void throwError(const std::string& message) {
    val::global("Error").new_(message).throw_();
}

/// The most node-steps one step() call may do: a few seconds of this module on one core, so the
/// page never freezes on one call; more is refused with the chunk size to use instead.
constexpr double kMaxNodeStepsPerCall = 2e8;

class Simulation {
public:
    explicit Simulation(Scene scene)
        : scene_(std::move(scene)),
          sceneSeabed_(scene_.world.settings.seabed),
          sceneCanopy_(scene_.world.settings.canopy) {
        scene_.world.settings.solver.threads = 1;
        if (const std::string error = rebuild(/*keepMotion=*/false); !error.empty())
            throw std::runtime_error(error);
    }

    // ---- stepping and reading ---------------------------------------------------------------
    /// `count` solver steps of the scene's time step; returns the last step's report flags
    /// (0 = nothing to report).
    unsigned step(int count) {
        const double nodes = double(std::max<std::size_t>(1, world_->totalNodeCount()));
        if (count < 0) throwError("step: the count must be >= 0");
        if (count > 1 && double(count) * nodes > kMaxNodeStepsPerCall) {  // one step always runs
            throwError("step: " + std::to_string(count) + " steps of " +
                       std::to_string(world_->totalNodeCount()) +
                       " nodes is more than one call may do (the page would freeze); call step(" +
                       std::to_string(
                           std::max(1LL, static_cast<long long>(kMaxNodeStepsPerCall / nodes))) +
                       ") repeatedly instead");
        }
        unsigned flags = 0;
        for (int k = 0; k < count; ++k) flags = world_->step().flags;
        world_->copyAllNodePositions(positions_);
        return flags;
    }
    double time() const { return world_->time(); }
    double timeStep() const { return world_->settings().solver.timeStep; }
    std::size_t fiberCount() const { return world_->fiberCount(); }
    std::size_t nodeCount() const { return world_->totalNodeCount(); }
    std::string precision() const {
        return std::string(nameOf(world_->settings().solver.precision));
    }
    std::string name() const { return scene_.name; }
    double duration() const { return scene_.duration; }

    /// x, y, z of every node, fiber after fiber, as of the last step (Float64Array view).
    val positions() const { return view(positions_); }
    /// The first node of each fiber in positions(), and the total at the end (Uint32Array).
    val fiberOffsets() const { return view(fiberOffsets_); }
    /// |moment| each node's joint transmits, N m, figure 11's colouring (Float32Array view).
    val moments() {
        std::size_t at = 0;
        for (FiberId f = 0; f < world_->fiberCount(); ++f) {
            for (int i = 0; i < world_->nodeCount(f); ++i)
                moments_[at++] = float(world_->transmittedMoment(f, i));
        }
        return view(moments_);
    }

    // ---- the skin ---------------------------------------------------------------------------
    /// Rebuilds the skin's positions and normals from the current shape.
    void updateSkin() { skinBuilder_->update(*world_, mesh_); }
    val skinPositions() const { return view(mesh_.positions); }
    val skinNormals() const { return view(mesh_.normals); }
    val skinColours() const { return view(colours_); }
    val skinIndices() const { return view(mesh_.indices); }
    /// The node (an index into positions() / 3) each skin vertex rides on (Uint32Array), to
    /// colour the skin by a per-node value such as moments().
    val skinVertexNodes() const { return view(vertexNodes_); }

    // The skin built by a vertex shader instead: every vertex rides rigidly on its node's skin
    // frame, so a page needs only the frames each frame (3 x 4 floats a node, a tenth of the
    // skin's size) and, once, each vertex's place in its frame.
    /// Rebuilds nodeFrames() from the current shape.
    void updateNodeFrames() {
        std::size_t at = 0;
        for (FiberId f = 0; f < world_->fiberCount(); ++f) {
            skin::skinFrames(*world_, f, frameScratch_);
            for (const skin::SkinFrame& frame : frameScratch_) {
                for (const Vec3& v : {frame.position, frame.tangent, frame.normal}) {
                    nodeFrames_[at++] = float(v.x);
                    nodeFrames_[at++] = float(v.y);
                    nodeFrames_[at++] = float(v.z);
                    nodeFrames_[at++] = 0.0f;
                }
            }
        }
    }
    /// Per node: position, tangent, normal, each as x, y, z, 0 (the binormal is tangent x
    /// normal), as of the last updateNodeFrames() (Float32Array view).
    val nodeFrames() const { return view(nodeFrames_); }
    /// Per skin vertex: its position and its normal in its node's frame, as (normal, binormal,
    /// tangent) components: 6 floats (Float32Array view).
    val skinLocalFrames() const { return view(localFrames_); }

    // ---- marine snow ------------------------------------------------------------------------
    /// `count` specks drifting with the field around the fibers (0: none); they start now.
    std::string setMarineSnow(double count) {
        if (!(count >= 0.0 && count <= kMaxSnowSpecks))
            return "setMarineSnow: the count must be in [0, 1e6]";
        snow_.reset();
        snowPositions_.clear();
        if (count >= 1.0)
            snow_.emplace(marineSnowAround(*world_, std::size_t(count)), world_->time());
        return {};
    }
    /// The specks carried to the world's time, x, y, z each (Float32Array view).
    val marineSnow() {
        if (snow_) {
            snow_->advanceTo(world_->field(), world_->time());
            snowPositions_.assign(snow_->positions().begin(), snow_->positions().end());
        }
        return view(snowPositions_);
    }

    // ---- scenery ----------------------------------------------------------------------------
    /// Terrain and rocks, in world coordinates: [{name, positions, normals, colours, indices}].
    val sceneryMeshes() const {
        val meshes = val::array();
        const Obstacles& o = scene_.world.obstacles;
        if (o.terrain)
            meshes.call<void>("push", meshObject("terrain", scenery::terrainMesh(*o.terrain)));
        for (std::size_t i = 0; i < o.rocks.size(); ++i) {
            meshes.call<void>(
                "push", meshObject("rock " + std::to_string(i), scenery::rockMesh(o.rocks[i])));
        }
        return meshes;
    }
    /// Carrier i's fish in its own frame, one metre long (scale it by fishLength(i)).
    val fishMesh(std::size_t i) const {
        const Carrier& c = carrierAt(i, "fishMesh");
        return meshObject(c.name, scenery::fishMesh(c.look));
    }
    double fishLength(std::size_t i) const {
        return scenery::fishLength(carrierAt(i, "fishLength").look, *world_);
    }

    // ---- the field's objects ----------------------------------------------------------------
    std::size_t carrierCount() const { return field().carriers.size(); }
    /// {name, position, forward, left, up} of carrier i now.
    val carrier(std::size_t i) const {
        const Carrier& c = carrierAt(i, "carrier");
        const CarrierPose pose = field().carrierPose(i, world_->time());
        val o = val::object();
        o.set("name", c.name);
        o.set("position", vec3(pose.position));
        o.set("forward", vec3(pose.forward));
        o.set("left", vec3(pose.left));
        o.set("up", vec3(pose.up));
        return o;
    }
    std::size_t singularityCount() const { return field().singularities.size(); }
    /// {name, kind, carrier (-1: none), center (in the world, now), phi, axis} of singularity i.
    val singularity(std::size_t i) const {
        if (i >= field().singularities.size())
            throwError("singularity: no singularity " + std::to_string(i) + " (there are " +
                       std::to_string(field().singularities.size()) + ")");
        const Singularity& s = field().singularities[i];
        const double t = world_->time();
        val o = val::object();
        o.set("name", s.name);
        o.set("kind", std::string(nameOf(s.kind)));
        o.set("carrier", s.carrier);
        o.set("center", vec3(field().centerAt(i, t)));
        o.set("phi", s.phi.at(t));
        o.set("axis", vec3(s.axis.at(t)));
        return o;
    }
    /// Moves carrier i's whole path by (dx, dy, dz) m: a dragged fish.
    std::string moveCarrier(std::size_t i, double dx, double dy, double dz) {
        if (i >= field().carriers.size()) return "moveCarrier: no carrier " + std::to_string(i);
        if (!finite(dx, dy, dz)) return "moveCarrier: the offset must be finite";
        Carrier& c = editableField().carriers[i];
        const Track<Vec3> moved = offsetTrack(c.path, Vec3(dx, dy, dz));
        if (!allFinite(moved)) return "moveCarrier: the path would leave the finite numbers";
        c.path = moved;
        fieldEdited();
        return {};
    }
    /// Moves singularity i's centre track by (dx, dy, dz) m; one riding a carrier moves it.
    std::string moveSingularity(std::size_t i, double dx, double dy, double dz) {
        if (i >= field().singularities.size())
            return "moveSingularity: no singularity " + std::to_string(i);
        if (field().singularities[i].carrier >= 0)
            return moveCarrier(std::size_t(field().singularities[i].carrier), dx, dy, dz);
        if (!finite(dx, dy, dz)) return "moveSingularity: the offset must be finite";
        Singularity& s = editableField().singularities[i];
        // The offsets are finite; their sum with the centre need not be (1e308 + 1e308).
        const Track<Vec3> moved = offsetTrack(s.center, Vec3(dx, dy, dz));
        if (!allFinite(moved)) return "moveSingularity: the centre would leave the finite numbers";
        s.center = moved;
        fieldEdited();
        return {};
    }
    /// A Source becomes a Hole and the other way round.
    std::string toggleSourceHole(std::size_t i) {
        if (i >= field().singularities.size())
            return "toggleSourceHole: no singularity " + std::to_string(i);
        Singularity& s = editableField().singularities[i];
        if (s.kind == SingularityKind::Source) {
            s.kind = SingularityKind::Hole;
        } else if (s.kind == SingularityKind::Hole) {
            s.kind = SingularityKind::Source;
        } else {
            return "toggleSourceHole: singularity " + std::to_string(i) + " is a " +
                   std::string(nameOf(s.kind)) + ", not a source or a hole";
        }
        fieldEdited();
        return {};
    }
    /// The current: every Directional singularity's speed (m/s) and heading (degrees from +x,
    /// about z); with none, one is added. Its tilt out of the horizontal is kept.
    std::string setCurrent(double speed, double headingDegrees) {
        if (!std::isfinite(speed) || !std::isfinite(headingDegrees))
            return "setCurrent: the speed and the heading must be finite";
        FlowField& f = editableField();
        bool found = false;
        for (Singularity& s : f.singularities) found |= s.kind == SingularityKind::Directional;
        if (!found) {
            Singularity current;
            current.kind = SingularityKind::Directional;
            current.name = "current";
            current.axis.set(Vec3(1, 0, 0));
            f.singularities.push_back(current);
        }
        const double a = headingDegrees * std::numbers::pi / 180.0;
        for (Singularity& s : f.singularities) {
            if (s.kind != SingularityKind::Directional) continue;
            const Vec3 d = s.axis.at(world_->time());
            s.axis.set(Vec3(std::cos(a), std::sin(a), d.z));
            s.phi.set(speed);
        }
        fieldEdited();
        return {};
    }
    /// Speed (m/s) and heading (degrees) of the first Directional singularity, or [0, 0].
    val current() const {
        val a = val::array();
        for (const Singularity& s : field().singularities) {
            if (s.kind != SingularityKind::Directional) continue;
            const Vec3 d = s.axis.at(world_->time());
            a.call<void>("push", s.phi.at(world_->time()),
                         std::atan2(d.y, d.x) * 180.0 / std::numbers::pi);
            return a;
        }
        a.call<void>("push", 0.0, 0.0);
        return a;
    }

    // ---- the solver's parameters (each rebuilds the world and keeps its motion) -------------
    /// Multiplies every fiber's K by `scale` (of the scene's).
    std::string setStiffnessScale(double scale) {
        if (!(scale > 0.0 && scale < 1e6))
            return "setStiffnessScale: the scale must be in (0, 1e6)";
        const double previous = std::exchange(stiffnessScale_, scale);
        std::string error = rebuild(true);
        if (!error.empty()) stiffnessScale_ = previous;  // the old world runs on
        return error;
    }
    /// Sets every fiber's exponent n (eq. 11); 0 or less restores each fiber's own.
    std::string setExponent(double n) {
        if (!(n <= kMaxExponent)) return "setExponent: n must be at most 64";
        const double previous = std::exchange(exponent_, n);
        std::string error = rebuild(true);
        if (!error.empty()) exponent_ = previous;
        return error;
    }
    /// One setting by its scene-file key (settingsTable()), rebuilding the world with its
    /// motion kept; '' or why not (the value and the world are then as they were).
    std::string setSetting(const std::string& key, const val& value) {
        WorldSettings next = scene_.world.settings;
        std::string error = "setSetting: no setting '" + key + "'";
        forEachSetting(next, [&](const SettingInfo& info, auto& member, const auto& range) {
            if (info.key != key) return;
            error = info.saved ? assignSetting(member, range, value, key)
                               : key + " is the machine's, not the scene's";
        });
        if (!error.empty()) return error;
        return applySettings(next);
    }
    /// Every setting now, by its key.
    val settings() const {
        val out = val::object();
        forEachSetting(world_->settings(),
                       [&](const SettingInfo& info, const auto& value, const auto&) {
                           out.set(std::string(info.key), settingValue(value));
                       });
        return out;
    }
    std::string setRelaxation(double relaxation) {
        return setSetting("relaxation", val(relaxation));
    }
    /// The scene's own seabed (true: by default no flow into the terrain and rocks, the boundary
    /// layer and the canopy's shelter) or the paper's open sea (false), to compare
    /// (docs/flow.md).
    std::string setSeabed(bool scenes) {
        WorldSettings next = scene_.world.settings;
        next.seabed = sceneSeabed_;
        next.canopy = sceneCanopy_;
        if (!scenes) {
            next.seabed.flow = SeabedFlow::Open;
            next.seabed.boundaryLayer = BoundaryLayer::None;
            next.canopy.shelter = CanopyShelter::None;
        }
        return applySettings(next);
    }
    /// Whether the field is shaped by a seabed now (false in the open sea or with no obstacles).
    bool seabedShapesTheFlow() const { return field().seabed.shapesTheFlow(); }
    double stiffnessScale() const { return stiffnessScale_; }
    double exponent() const { return exponent_; }
    double relaxation() const { return world_->settings().solver.relaxation; }
    /// Back to t = 0 with the edits kept; '' or what went wrong.
    std::string reset() { return rebuild(false); }

    // ---- the field itself --------------------------------------------------------------------
    /// V(p, t) at the points of a Float64Array (x, y, z, ...) as a new Float64Array.
    val velocities(const val& points, double time) const {
        const std::vector<double> p = emscripten::convertJSArrayToNumberVector<double>(points);
        std::vector<double> v(p.size() - p.size() % 3);
        for (std::size_t i = 0; i + 2 < p.size(); i += 3) {
            const Vec3 u = field().velocityAt(Vec3(p[i], p[i + 1], p[i + 2]), time);
            v[i] = u.x;
            v[i + 1] = u.y;
            v[i + 2] = u.z;
        }
        return val::global("Float64Array").new_(view(v));
    }

private:
    static bool finite(double x, double y, double z) {
        return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
    }
    static bool allFinite(const Track<Vec3>& track) {
        for (const auto& key : track.keys())
            if (!finite(key.value.x, key.value.y, key.value.z)) return false;
        return true;
    }
    const Carrier& carrierAt(std::size_t i, const char* what) const {
        if (i >= field().carriers.size())
            throwError(std::string(what) + ": no carrier " + std::to_string(i) + " (there are " +
                       std::to_string(field().carriers.size()) + ")");
        return field().carriers[i];
    }
    const FlowField& field() const { return scene_.world.field; }
    FlowField& editableField() { return scene_.world.field; }
    void fieldEdited() { world_->field() = scene_.world.field; }

    // The world for the edited description: from t = 0, or going on from the old world's motion.
    // When it cannot be built, the old one is kept and the reason returned.
    // The world rebuilt with `next` (its motion kept where the precision allows), or the reason
    // it could not be, with everything left as it was.
    std::string applySettings(const WorldSettings& next) {
        if (const std::string conflict = settingsConflict(next); !conflict.empty()) return conflict;
        const WorldSettings previous = scene_.world.settings;
        const bool samePrecision = next.solver.precision == previous.solver.precision;
        scene_.world.settings = next;
        scene_.world.settings.solver.threads = 1;
        scene_.world.field.seabed = seabedOf(scene_.world);
        std::string error = rebuild(samePrecision);
        if (!error.empty()) {
            scene_.world.settings = previous;
            scene_.world.field.seabed = seabedOf(scene_.world);
        }
        return error;
    }

    std::string rebuild(bool keepMotion) {
        WorldDesc desc = scene_.world;
        for (FiberDesc& f : desc.fibers) {
            f.stiffness *= stiffnessScale_;
            if (exponent_ > 0.0) f.exponent = exponent_;
        }
        try {
            auto world = std::make_unique<World>(desc);
            if (keepMotion && world_) world->restoreState(world_->saveState());
            world_ = std::move(world);
        } catch (const std::exception& e) {
            return e.what();
        }
        skinBuilder_ =
            std::make_unique<skin::SkinBuilder>(*world_, skin::SkinSettings{kRingVertices, 1});
        mesh_ = skinBuilder_->build(*world_);
        colours_ = skin::vertexColours(*world_, mesh_);
        fiberOffsets_.assign(1, 0);
        vertexNodes_.assign(mesh_.positions.size(), 0);
        for (FiberId f = 0; f < world_->fiberCount(); ++f) {
            const int nodes = world_->nodeCount(f);
            const skin::Mesh::Range& range = mesh_.fibers[f];
            for (std::uint32_t v = 0; v < range.vertexCount; ++v) {
                vertexNodes_[range.firstVertex + v] =
                    fiberOffsets_.back() +
                    std::uint32_t(skin::vertexNode(world_->fiberDesc(f).look.skin, nodes,
                                                   kRingVertices, int(v)));
            }
            fiberOffsets_.push_back(fiberOffsets_.back() + std::uint32_t(nodes));
        }
        nodeFrames_.resize(world_->totalNodeCount() * 12);
        localFrames_.assign(mesh_.positions.size() * 6, 0.0f);
        for (FiberId f = 0; f < world_->fiberCount(); ++f) {
            skin::skinFrames(*world_, f, frameScratch_);
            const skin::Mesh::Range& range = mesh_.fibers[f];
            for (std::uint32_t v = range.firstVertex; v < range.firstVertex + range.vertexCount;
                 ++v) {
                const skin::SkinFrame& frame = frameScratch_[vertexNodes_[v] - fiberOffsets_[f]];
                const Vec3 d = Vec3(mesh_.positions[v]) - frame.position;
                const Vec3 n = Vec3(mesh_.normals[v]);
                float* local = &localFrames_[6 * std::size_t(v)];
                for (const Vec3& axis : {frame.normal, frame.binormal, frame.tangent}) {
                    local[0] = float(glm::dot(d, axis));
                    local[3] = float(glm::dot(n, axis));
                    ++local;
                }
            }
        }
        positions_.resize(world_->totalNodeCount());
        moments_.resize(world_->totalNodeCount());
        world_->copyAllNodePositions(positions_);
        return {};
    }

    Scene scene_;
    SeabedSettings sceneSeabed_;  // as the scene file has it
    CanopySettings sceneCanopy_;
    double stiffnessScale_ = 1.0, exponent_ = 0.0;
    std::unique_ptr<World> world_;
    std::unique_ptr<skin::SkinBuilder> skinBuilder_;
    skin::Mesh mesh_;
    std::vector<glm::vec3> colours_;
    std::vector<std::uint32_t> fiberOffsets_, vertexNodes_;
    std::vector<Vec3> positions_;
    std::vector<float> moments_, nodeFrames_, localFrames_;
    std::vector<skin::SkinFrame> frameScratch_;
    std::optional<MarineSnow> snow_;
    std::vector<glm::vec3> snowPositions_;
};

/// {simulation: Simulation or null, diagnostics: [{severity, file, line, column, keyPath,
/// message, text}]}. `text` is a string or the file's bytes (a Uint8Array). Options:
/// precision "double" or "single" overrides the scene's; allowUnknownKeys: true accepts a scene
/// whose only problems are unknown keys, as the command line's --allow-unknown-keys does.
val loadScene(const std::string& text, const std::string& fileName, const val& options) {
    val result = val::object();
    val diagnostics = val::array();
    result.set("simulation", val::null());
    result.set("diagnostics", diagnostics);
    const auto fail = [&](const std::string& message) {
        Diagnostic d;
        d.file = fileName;
        d.message = message;
        diagnostics.call<void>("push", diagnosticObject(d));
        return result;
    };
    const bool given = options.typeOf().as<std::string>() == "object" && !options.isNull();
    std::optional<Precision> forced;
    if (given && options["precision"].typeOf().as<std::string>() == "string") {
        const std::string precision = options["precision"].as<std::string>();
        forced = parseName<Precision>(precision);
        if (!forced) return fail("precision \"" + precision + "\": use \"double\" or \"single\"");
    }
    const bool allowUnknownKeys = given && options["allowUnknownKeys"].as<bool>();
    SceneLoadOptions loadOptions;
    loadOptions.memoryBudget = kMemoryBudget;
    SceneLoadResult loaded = parseScene(text, fileName, loadOptions);
    for (const Diagnostic& d : loaded.diagnostics)
        diagnostics.call<void>("push", diagnosticObject(d));
    if (!loaded.scene) return result;
    if (loaded.hasUnknownKeys() && !allowUnknownKeys) {
        return fail(
            "unknown keys (see the warnings above); fix them or load with "
            "allowUnknownKeys to ignore them");
    }
    if (forced) loaded.scene->world.settings.solver.precision = *forced;
    try {
        result.set("simulation", val(std::make_unique<Simulation>(std::move(*loaded.scene))));
    } catch (const std::exception& e) {
        return fail(std::string("the scene could not be built: ") + e.what());
    }
    return result;
}

}  // namespace
}  // namespace anemone::web

EMSCRIPTEN_BINDINGS(anemone) {
    using namespace anemone::web;
    emscripten::function("loadScene", &loadScene);
    emscripten::function("settingsTable", &settingsTable);
    emscripten::class_<Simulation>("Simulation")
        .function("step", &Simulation::step)
        .property("time", &Simulation::time)
        .property("timeStep", &Simulation::timeStep)
        .property("fiberCount", &Simulation::fiberCount)
        .property("nodeCount", &Simulation::nodeCount)
        .property("precision", &Simulation::precision)
        .property("name", &Simulation::name)
        .property("duration", &Simulation::duration)
        .function("positions", &Simulation::positions)
        .function("fiberOffsets", &Simulation::fiberOffsets)
        .function("moments", &Simulation::moments)
        .function("updateSkin", &Simulation::updateSkin)
        .function("skinPositions", &Simulation::skinPositions)
        .function("skinNormals", &Simulation::skinNormals)
        .function("skinColours", &Simulation::skinColours)
        .function("skinIndices", &Simulation::skinIndices)
        .function("skinVertexNodes", &Simulation::skinVertexNodes)
        .function("updateNodeFrames", &Simulation::updateNodeFrames)
        .function("nodeFrames", &Simulation::nodeFrames)
        .function("skinLocalFrames", &Simulation::skinLocalFrames)
        .function("setMarineSnow", &Simulation::setMarineSnow)
        .function("marineSnow", &Simulation::marineSnow)
        .function("sceneryMeshes", &Simulation::sceneryMeshes)
        .function("fishMesh", &Simulation::fishMesh)
        .function("fishLength", &Simulation::fishLength)
        .property("carrierCount", &Simulation::carrierCount)
        .function("carrier", &Simulation::carrier)
        .property("singularityCount", &Simulation::singularityCount)
        .function("singularity", &Simulation::singularity)
        .function("moveCarrier", &Simulation::moveCarrier)
        .function("moveSingularity", &Simulation::moveSingularity)
        .function("toggleSourceHole", &Simulation::toggleSourceHole)
        .function("setCurrent", &Simulation::setCurrent)
        .function("current", &Simulation::current)
        .function("setStiffnessScale", &Simulation::setStiffnessScale)
        .function("setExponent", &Simulation::setExponent)
        .function("setRelaxation", &Simulation::setRelaxation)
        .function("setSeabed", &Simulation::setSeabed)
        .function("setSetting", &Simulation::setSetting)
        .function("settings", &Simulation::settings)
        .property("seabedShapesTheFlow", &Simulation::seabedShapesTheFlow)
        .property("stiffnessScale", &Simulation::stiffnessScale)
        .property("exponent", &Simulation::exponent)
        .property("relaxation", &Simulation::relaxation)
        .function("reset", &Simulation::reset)
        .function("velocities", &Simulation::velocities);
}
