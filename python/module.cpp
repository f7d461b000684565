// The Python module `anemone` (its compiled part, anemone._anemone): scenes, worlds, bulk reads
// into NumPy, saved states, the field. Names and units are the scene format's (SI, z up).
// python/anemone/__init__.py adds SceneError and load_scene on top; __init__.pyi has the types.
#include <anemone/anemone.hpp>
#include <anemone/scene.hpp>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"

#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

using namespace anemone;
using namespace anemone::python;

namespace {

// Every node's position, fiber after fiber, into `out` (n_nodes x 3 doubles).
void copyPositions(const World& world, double* out) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    world.copyAllNodePositions(
        std::span<Vec3>(reinterpret_cast<Vec3*>(out), world.totalNodeCount()));
}

std::vector<std::string> singularityNames(const FlowField& field) {
    std::vector<std::string> names;
    for (const Singularity& s : field.singularities) names.push_back(s.name);
    return names;
}

// A linear track through (times[k], points[k]), clamped at both ends.
Track<Vec3> linearTrack(const std::vector<double>& times, const Array& points, const char* what) {
    const std::vector<Vec3> at = pointsOf(points, what);
    if (at.empty() || at.size() != times.size())
        throw std::invalid_argument(std::string(what) + ": one point per time, at least one");
    std::vector<Key<Vec3>> keys;
    for (std::size_t k = 0; k < at.size(); ++k) {
        if (k > 0 && !(times[k] > times[k - 1]))
            throw std::invalid_argument(std::string(what) + ": times must increase");
        keys.push_back({times[k], at[k]});
    }
    return Track<Vec3>(std::move(keys), Interpolation::Linear, Extrapolation::Clamp);
}

py::dict reportDict(const StepReport& r) {
    py::list breaks;
    for (const FiberBreak& b : r.breaks) {
        breaks.append(py::dict(py::arg("fiber") = b.fiber, py::arg("node") = b.node,
                               py::arg("time") = b.time));
    }
    return py::dict(py::arg("time") = r.time, py::arg("node_steps") = r.nodeSteps,
                    py::arg("ok") = r.ok(), py::arg("clamp_count") = r.clampCount,
                    py::arg("nan_guard_count") = r.nanGuardCount,
                    py::arg("unsettled_count") = r.unsettledCount, py::arg("breaks") = breaks);
}

}  // namespace

PYBIND11_MODULE(_anemone, m) {
    m.doc() =
        "anemone: fibers (sea-anemone tentacles, seagrass, kelp) animated in real time by a "
        "field of key-framed singularities (Aliaga and Larboulette, SCCG 2009).";

    py::class_<Diagnostic>(m, "Diagnostic", "One problem found in a scene file.")
        .def_readonly("file", &Diagnostic::file)
        .def_readonly("line", &Diagnostic::line, "1-based; 0 when the whole file is meant")
        .def_readonly("column", &Diagnostic::column, "1-based")
        .def_readonly("key_path", &Diagnostic::keyPath, "e.g. fiber[2].radii[3]")
        .def_readonly("message", &Diagnostic::message)
        .def_property_readonly(
            "is_error",
            [](const Diagnostic& d) { return d.severity == Diagnostic::Severity::Error; })
        .def("__str__", &Diagnostic::format)
        .def("__repr__", [](const Diagnostic& d) { return "<Diagnostic " + d.format() + ">"; });

    py::class_<Scene>(m, "Scene", "A scene read from a TOML file: its world and its metadata.")
        .def_readonly("name", &Scene::name)
        .def_readonly("description", &Scene::description)
        .def_readonly("duration", &Scene::duration, "s, how long a run lasts by default")
        .def_property_readonly("fiber_count", [](const Scene& s) { return s.world.fibers.size(); })
        .def_property_readonly("node_count", [](const Scene& s) { return nodeTotal(s.world); })
        .def_property_readonly(
            "camera",
            [](const Scene& s) -> py::object {
                if (!s.camera) return py::none();
                return py::dict(py::arg("position") = listOf(s.camera->position.at(0.0)),
                                py::arg("target") = listOf(s.camera->target.at(0.0)),
                                py::arg("fov") = s.camera->fovDegrees);
            },
            "The [camera] table at t = 0 (position, target in m; fov: vertical, degrees), or "
            "None.")
        .def_property_readonly(
            "fiber_node_counts",
            [](const Scene& s) {
                std::vector<std::size_t> counts;
                for (const FiberDesc& f : s.world.fibers) counts.push_back(f.restNodes.size());
                return counts;
            },
            "Nodes per fiber, in fiber order.")
        .def_property_readonly(
            "time_step", [](const Scene& s) { return s.world.settings.solver.timeStep; },
            "The solver's time step, s.")
        .def_property_readonly(
            "fiber_families",
            [](const Scene& s) {
                const std::vector<FiberId> families = fiberFamilies(s.world);
                return py::array_t<std::uint32_t>(py::ssize_t(families.size()), families.data());
            },
            "Per fiber, its family: the smallest index among the fibers it moves with (its "
            "anchor, the tentacles on it, its guides). Families meet only through the field, so "
            "runs of separate families give the bits of the whole run.")
        .def(
            "select_fibers",
            [](const Scene& s, const std::vector<FiberId>& fibers) {
                Scene selected = s;
                selected.world = selectFibers(s.world, fibers);
                return selected;
            },
            py::arg("fibers"),
            "A copy with only `fibers` (increasing indices, whole families), their anchors and "
            "guides renumbered; ValueError when the selection splits a family.")
        .def(
            "with_stiffness",
            [](const Scene& scene, const std::string& group, double stiffness) {
                if (!(stiffness > 0.0) || !std::isfinite(stiffness))
                    throw std::invalid_argument("with_stiffness: K must be finite and > 0");
                Scene edited = scene;
                for (FiberDesc& f : edited.world.fibers) {
                    if (f.look.group == group) f.stiffness = stiffness;
                }
                return edited;
            },
            py::arg("group"), py::arg("stiffness"),
            "A copy whose fibers of `group` (World.fiber_groups) have stiffness K (N/m^(n+1)).")
        .def_property_readonly("singularity_names",
                               [](const Scene& s) { return singularityNames(s.world.field); });

    m.def(
        "_load_scene",
        [](const std::filesystem::path& path, bool allowOutsideFiles) {
            SceneLoadOptions options;
            options.allowOutsideFiles = allowOutsideFiles;
            SceneLoadResult result = loadSceneFile(path, options);
            return py::make_tuple(result.scene ? py::cast(std::move(*result.scene)) : py::none(),
                                  result.diagnostics, result.hasUnknownKeys());
        },
        py::arg("path"), py::arg("allow_outside_files") = false,
        "The scene (or None) and every diagnostic; load_scene raises SceneError instead.");

    m.def(
        "meadow_benchmark",
        [](int blades, int nodes, int fish, int threads, const std::string& precision) {
            const builders::MeadowBenchmark params{blades, nodes, fish, 1};
            if (const std::string problem = builders::validate(params); !problem.empty())
                throw std::invalid_argument("meadow_benchmark: " + problem);
            WorldDesc desc = builders::meadowBenchmark(params);
            desc.settings.solver.threads = threadsArgument(threads);
            desc.settings.solver.precision = enumArgument<Precision>(precision, "precision");
            return World(desc);
        },
        py::arg("blades") = 100000, py::arg("nodes") = 10, py::arg("fish") = 16,
        py::arg("threads") = 0, py::arg("precision") = "double",
        "The benchmark meadow of `anemone bench --meadow BLADES`: blades of `nodes` nodes 3 cm "
        "apart under a current with a wave, and `fish` fish carrying Sources and Holes.");

    py::class_<WorldState>(m, "WorldState",
                           "A world's motion at one time (World.save_state / restore_state).")
        .def_property_readonly("time", &WorldState::time, "s")
        .def_property_readonly("bytes", &WorldState::bytes, "memory held");

    py::class_<Timeline>(m, "Timeline",
                         "Saved states along a world's time, for a host that scrubs (a DCC's "
                         "timeline): scrubbing back restores the latest state before the new "
                         "time and simulates only from there. A state is kept every `interval` "
                         "s; past `max_bytes`, every other one is dropped and the interval "
                         "doubles.")
        .def(py::init<double, std::size_t>(), py::arg("interval") = 0.5,
             py::arg("max_bytes") = std::size_t(512) << 20)
        .def("record", &Timeline::record, py::arg("world"),
             "Keeps the world's state when it has passed the next mark.")
        .def("restore_before", &Timeline::restoreBefore, py::arg("world"), py::arg("time"),
             "Puts the world at the latest state at or before `time` (s); False when none.")
        .def("drop_after", &Timeline::dropAfter, py::arg("time"),
             "Forgets the states after `time` (an edit changes what comes after it).")
        .def("__len__", &Timeline::size);

    py::class_<MarineSnow>(m, "MarineSnow",
                           "Marine snow: specks carried by the field (tracers on its "
                           "streamlines), in a periodic box around a world's fibers, fish and "
                           "singularities.")
        .def(py::init([](const World& world, std::size_t count, std::uint64_t seed) {
                 if (count > std::size_t(10'000'000))
                     throw std::invalid_argument("MarineSnow: count must be at most 1e7");
                 return MarineSnow(marineSnowAround(world, count, seed), world.time());
             }),
             py::arg("world"), py::arg("count") = 20000, py::arg("seed") = 1)
        .def(
            "advance_to",
            [](MarineSnow& snow, const FlowField& field, double time, double maxStep) {
                if (!(maxStep > 0.0))
                    throw std::invalid_argument("advance_to: max_step must be > 0");
                if (!std::isfinite(time))
                    throw std::invalid_argument("advance_to: time must be finite");
                // In chunks of 1,000 RK4 steps, so that Ctrl-C stops a drift of any length.
                const double from = time < snow.time() ? time : snow.time();
                if (time < snow.time()) snow.advanceTo(field, time, maxStep);  // starts over
                const double chunk = 1000.0 * maxStep;
                const double chunks = std::ceil((time - from) / chunk);
                if (!(chunks < 9e15))
                    throw std::invalid_argument("advance_to: more RK4 steps than can be counted");
                interruptibly(static_cast<long long>(chunks), [&](long long k) {
                    snow.advanceTo(field, std::min(time, from + double(k + 1) * chunk), maxStep);
                });
            },
            py::arg("field"), py::arg("time"), py::arg("max_step") = MarineSnow::kDefaultMaxStep,
            "Carries the specks to `time` (s) in RK4 steps of at most `max_step` s; an earlier "
            "time starts over from the first spread. Ctrl-C raises KeyboardInterrupt, with the "
            "specks where they had got to.")
        .def_property_readonly(
            "positions",
            [](const MarineSnow& snow) {
                Array out({py::ssize_t(snow.positions().size()), py::ssize_t(3)});
                std::memcpy(out.mutable_data(), snow.positions().data(),
                            snow.positions().size() * sizeof(Vec3));
                return out;
            },
            "(N, 3) float64 array of the specks, m (a copy).")
        .def_property_readonly("time", &MarineSnow::time)
        .def_property_readonly("box", [](const MarineSnow& snow) {
            return py::make_tuple(listOf(snow.settings().boxMin), listOf(snow.settings().boxMax));
        });

    py::class_<FlowField>(m, "Field", "The flow field: singularities and the carriers (fish).")
        .def(
            "velocity",
            [](const FlowField& field, const Array& points, double time) {
                const std::vector<Vec3> at = pointsOf(points, "velocity: points");
                Array out({py::ssize_t(at.size()), py::ssize_t(3)});
                double* v = out.mutable_data();
                {
                    py::gil_scoped_release release;
                    const FieldSnapshot snapshot = field.snapshot(time);
                    for (std::size_t i = 0; i < at.size(); ++i) {
                        const Vec3 u = sampleVelocity(snapshot, at[i]);
                        v[3 * i] = u.x;
                        v[3 * i + 1] = u.y;
                        v[3 * i + 2] = u.z;
                    }
                }
                return out;
            },
            py::arg("points"), py::arg("time"),
            "V(p, t) at every row of an (N, 3) array of points (m), as an (N, 3) array (m/s).")
        .def_property_readonly("singularity_names", &singularityNames)
        .def_property_readonly("carrier_names",
                               [](const FlowField& f) {
                                   std::vector<std::string> names;
                                   for (const Carrier& c : f.carriers) names.push_back(c.name);
                                   return names;
                               })
        .def(
            "add_singularity",
            [](FlowField& f, const std::string& kind, const std::vector<double>& center, double phi,
               double phiMax, const std::vector<double>& axis, const std::string& name,
               int carrier) {
                if (carrier < -1 || carrier >= int(f.carriers.size()))
                    throw std::invalid_argument("add_singularity: no carrier " +
                                                std::to_string(carrier));
                Singularity s;
                s.carrier = carrier;
                s.kind = enumArgument<SingularityKind>(kind, "kind");
                s.center = vec3Of(center, "center");
                s.phi = phi;
                s.phiMax = phiMax;
                s.axis = vec3Of(axis, "axis");
                s.name = name.empty()
                             ? std::string(nameOf(s.kind)) + std::to_string(f.singularities.size())
                             : name;
                f.singularities.push_back(std::move(s));
                return f.singularities.size() - 1;
            },
            py::arg("kind"), py::arg("center") = std::vector<double>{0, 0, 0}, py::arg("phi") = 1.0,
            py::arg("phi_max") = 1.0, py::arg("axis") = std::vector<double>{0, 0, 1},
            py::arg("name") = "", py::arg("carrier") = -1,
            "Adds a singularity (kind: source, hole, whirlwind or directional; phi in m^3/s, or "
            "m/s for directional; phi_max in m/s; axis: the whirlwind's axis or the current's "
            "direction; carrier: the index of a carrier it rides on, its center then in the "
            "carrier's frame) and returns its index.")
        .def(
            "add_carrier",
            [](FlowField& f, const std::string& name, const std::vector<double>& times,
               const Array& points, const std::vector<double>& up, double length) {
                for (const Carrier& c : f.carriers) {
                    if (c.name == name)
                        throw std::invalid_argument("add_carrier: a carrier named \"" + name +
                                                    "\" exists");
                }
                Carrier carrier;
                carrier.name = name;
                carrier.path = linearTrack(times, points, "add_carrier");
                carrier.up = vec3Of(up, "add_carrier: up");
                carrier.look.length = length;
                f.carriers.push_back(std::move(carrier));
                return f.carriers.size() - 1;
            },
            py::arg("name"), py::arg("times"), py::arg("points"),
            py::arg("up") = std::vector<double>{0, 0, 1}, py::arg("length") = -1.0,
            "Adds a carrier (a fish) moving linearly through `points` ((k, 3), m) at `times` "
            "(s), its frame's z leaning to `up`; `length` m of fish drawn (negative: automatic, "
            "0: none). Returns its index; add_singularity(..., carrier=index) rides on it.")
        .def(
            "set_center",
            [](FlowField& f, std::size_t i, const std::vector<double>& c) {
                f.singularities.at(i).center.set(vec3Of(c, "center"));
            },
            py::arg("index"), py::arg("center"),
            "Moves singularity `index` (m; in its carrier's frame when it rides one). A host "
            "moving a fish calls this every step.")
        .def(
            "set_phi",
            [](FlowField& f, std::size_t i, double phi) { f.singularities.at(i).phi.set(phi); },
            py::arg("index"), py::arg("phi"),
            "Phi of singularity `index` (m^3/s; m/s directional).")
        .def(
            "set_phi_max",
            [](FlowField& f, std::size_t i, double v) { f.singularities.at(i).phiMax.set(v); },
            py::arg("index"), py::arg("phi_max"), "Phi_max of singularity `index`, m/s.")
        .def(
            "set_axis",
            [](FlowField& f, std::size_t i, const std::vector<double>& a) {
                f.singularities.at(i).axis.set(vec3Of(a, "axis"));
            },
            py::arg("index"), py::arg("axis"), "Axis (whirlwind) or direction (directional).")
        .def(
            "set_carrier_position",
            [](FlowField& f, std::size_t c, const std::vector<double>& p) {
                f.carriers.at(c).path.set(vec3Of(p, "position"));
            },
            py::arg("index"), py::arg("position"), "Puts carrier `index` (a fish) at a point, m.")
        .def(
            "set_center_path",
            [](FlowField& f, std::size_t i, const std::vector<double>& times, const Array& points) {
                f.singularities.at(i).center = linearTrack(times, points, "set_center_path");
            },
            py::arg("index"), py::arg("times"), py::arg("points"),
            "Singularity `index` moves through `points` ((k, 3), m) at `times` (k increasing "
            "s), linearly, held before the first and after the last. A host that drives a "
            "singularity frame by frame sets the path from the last frame to the next.")
        .def(
            "set_carrier_path",
            [](FlowField& f, std::size_t c, const std::vector<double>& times, const Array& points) {
                f.carriers.at(c).path = linearTrack(times, points, "set_carrier_path");
            },
            py::arg("index"), py::arg("times"), py::arg("points"),
            "The same for carrier `index` (a fish); its heading follows its velocity.")
        .def(
            "singularity",
            [](const FlowField& f, std::size_t i, double t) {
                const Singularity& s = f.singularities.at(i);
                return py::dict(
                    py::arg("name") = s.name, py::arg("kind") = std::string(nameOf(s.kind)),
                    py::arg("center") = listOf(s.center.at(t)),
                    py::arg("world_center") = listOf(f.centerAt(i, t)),
                    py::arg("phi") = s.phi.at(t), py::arg("phi_max") = s.phiMax.at(t),
                    py::arg("axis") = listOf(s.axis.at(t)), py::arg("carrier") = s.carrier,
                    py::arg("animated") = !s.center.isConstant());
            },
            py::arg("index"), py::arg("time") = 0.0,
            "Singularity `index` at time t: name, kind, center (in its carrier's frame when "
            "carrier >= 0), world_center, phi, phi_max, axis, carrier (-1: none), animated "
            "(whether its centre has keys).")
        .def(
            "carrier_pose",
            [](const FlowField& f, std::size_t c, double t) {
                if (c >= f.carriers.size()) throw py::index_error("carrier_pose: no such carrier");
                const CarrierPose pose = f.carrierPose(c, t);
                return py::dict(py::arg("position") = listOf(pose.position),
                                py::arg("forward") = listOf(pose.forward),
                                py::arg("left") = listOf(pose.left),
                                py::arg("up") = listOf(pose.up));
            },
            py::arg("index"), py::arg("time"),
            "Carrier `index`'s frame at time t: position (m) and the unit axes forward, left, up.")
        .def(
            "center_at",
            [](const FlowField& f, std::size_t i, double t) {
                const Vec3 c = f.centerAt(i, t);
                return std::vector<double>{c.x, c.y, c.z};
            },
            py::arg("index"), py::arg("time"), "World position of singularity `index` at time t.");

    m.def(
        "rewrite_scene",
        [](const std::string& originalText, const Scene& scene, const FlowField* field) {
            Scene edited = scene;
            if (field) edited.world.field = *field;
            std::string error;
            std::string text = rewriteScene(originalText, edited, error);
            if (!error.empty()) throw std::invalid_argument("rewrite_scene: " + error);
            return text;
        },
        py::arg("original_text"), py::arg("scene"), py::arg("field") = nullptr,
        "A scene file's text with its [solver], [fluid], [camera], [[carrier]] and "
        "[[singularity]] tables rewritten from `scene`, the singularities and carriers taken "
        "from `field` when given (a World's, after edits); every other table is kept as it was, "
        "comments are not.");

    bindGeometry(m);
    bindFiles(m);
    bindDescription(m);

    py::class_<World>(m, "World",
                      "Fibers in a flow field and the solver that moves them. Build one from a "
                      "Scene, or empty with settings and add fibers and singularities.")
        .def(py::init([](const py::kwargs& settings) { return World(settingsOf(settings)); }),
             "An empty world: settings by their scene-file keys (docs/scene-format.md), the rest "
             "at their defaults.")
        .def(py::init([](const Scene& scene, int threads, const std::string& isa) {
                 WorldDesc desc = scene.world;
                 desc.settings.solver.threads = threadsArgument(threads);
                 desc.settings.solver.instructionSet =
                     enumArgument<InstructionSet>(isa, "instruction_set");
                 return World(desc);
             }),
             py::arg("scene"), py::arg("threads") = 0, py::arg("instruction_set") = "best")
        .def(py::init([](const WorldDesc& desc, int threads, const std::string& isa) {
                 WorldDesc built = desc;
                 built.settings.solver.threads = threadsArgument(threads);
                 built.settings.solver.instructionSet =
                     enumArgument<InstructionSet>(isa, "instruction_set");
                 return World(built);
             }),
             py::arg("desc"), py::arg("threads") = 0, py::arg("instruction_set") = "best")
        .def(
            "add_fiber",
            [](World& w, const Array& nodes, const Array& radii, double stiffness, double exponent,
               double density, double youngModulus, double thickness) {
                return w.addFiber(fiberOf(nodes, radii, stiffness, exponent, density, youngModulus,
                                          thickness, "add_fiber"));
            },
            ANEMONE_FIBER_ARGUMENTS,
            "Adds a fiber at rest: nodes an (n, 3) array (m, the first is the root), radii (n,) "
            "(m), stiffness K (N/m^(n+1)) and exponent n of the paper's law (eq. 11: k = r^n K), "
            "density (kg/m^3, 0 = the fluid's), young_modulus E (Pa) and thickness (m, 0 = a "
            "round section) of the beam law. Before the first step only. Returns its id.")
        .def(
            "set_external_force",
            [](World& w, FiberId fiber, int node, const std::vector<double>& force) {
                if (fiber >= w.fiberCount() || node < 0 || node >= w.nodeCount(fiber))
                    throw std::invalid_argument("set_external_force: no such fiber or node");
                w.setExternalForce(fiber, node, vec3Of(force, "set_external_force: force"));
            },
            py::arg("fiber"), py::arg("node"), py::arg("force"),
            "An extra force on one node (N, world), added to its loads until changed.")
        .def("clear_external_forces", &World::clearExternalForces,
             "Removes every force set_external_force set.")
        .def(
            "step",
            [](World& w, std::optional<double> dt) {
                StepReport r;
                {
                    py::gil_scoped_release release;
                    r = dt ? w.step(*dt) : w.step();
                }
                return reportDict(r);
            },
            py::arg("dt") = py::none(),
            "Advances by dt s (default: the time step) and returns the step's report: time, "
            "node_steps, ok, clamp_count, nan_guard_count, unsettled_count, breaks. The GIL is "
            "released.")
        .def(
            "run",
            [](World& w, long long steps, long long every) {
                if (steps < 0 || every < 1)
                    throw std::invalid_argument("run: steps >= 0, every >= 1");
                const long long frames = steps / every;
                const double bytes = double(frames) * double(w.totalNodeCount()) * 24.0;
                if (bytes > double(defaultMemoryBudget())) {
                    throw std::invalid_argument(fmt::format(
                        "run: {} frames of {} nodes need {:.3g} GB, more than the memory budget "
                        "of {:.3g} GB; record fewer frames (a larger `every`) or run in parts",
                        frames, w.totalNodeCount(), bytes / 1e9,
                        double(defaultMemoryBudget()) / 1e9));
                }
                Array out({py::ssize_t(frames), py::ssize_t(w.totalNodeCount()), py::ssize_t(3)});
                double* data = out.mutable_data();
                const std::size_t frameSize = 3 * w.totalNodeCount();
                interruptibly(steps, [&](long long k) {
                    const long long s = k + 1;
                    w.step();
                    if (s % every == 0)
                        copyPositions(w, data + std::size_t(s / every - 1) * frameSize);
                });
                return out;
            },
            py::arg("steps"), py::arg("every") = 1,
            "Steps `steps` times and returns the positions after every `every`-th step as a "
            "(frames, n_nodes, 3) array (m). The GIL is released; Ctrl-C raises "
            "KeyboardInterrupt, with the world at the step where it stopped.")
        .def_property_readonly("time", &World::time, "simulated time, s")
        .def_property_readonly("fiber_count", &World::fiberCount)
        .def_property_readonly("node_count", &World::totalNodeCount, "nodes of every fiber")
        .def(
            "fiber",
            [](const World& w, FiberId f) {
                if (f >= w.fiberCount()) throw py::index_error("fiber: no such fiber");
                const FiberDesc& d = w.fiberDesc(f);
                std::vector<double> radii(d.radii.begin(), d.radii.end());
                return py::dict(
                    py::arg("stiffness") = d.stiffness, py::arg("exponent") = d.exponent,
                    py::arg("density") = d.density, py::arg("young_modulus") = d.youngModulus,
                    py::arg("thickness") = d.thickness, py::arg("radii") = radii,
                    py::arg("group") = d.look.group, py::arg("node_count") = w.nodeCount(f));
            },
            py::arg("index"),
            "Fiber `index`'s description: stiffness K (N/m^(n+1)), exponent n, density "
            "(kg/m^3, 0 = the fluid's), young_modulus (Pa), thickness (m, 0 = round), radii "
            "(m), group, node_count.")
        .def_property_readonly(
            "fiber_groups",
            [](const World& w) {
                std::vector<std::string> groups;
                for (FiberId f = 0; f < w.fiberCount(); ++f)
                    groups.push_back(w.fiberDesc(f).look.group);
                return groups;
            },
            "What each fiber is part of, as the builders name it (e.g. \"actinia-fragacea "
            "tentacle\", \"seagrass blade\"); empty for a plain fiber.")
        .def_property_readonly(
            "fiber_offsets",
            [](const World& w) {
                py::array_t<std::int64_t> out(py::ssize_t(w.fiberCount() + 1));
                auto* o = out.mutable_data();
                o[0] = 0;
                for (FiberId f = 0; f < w.fiberCount(); ++f) o[f + 1] = o[f] + w.nodeCount(f);
                return out;
            },
            "CSR offsets: fiber f's nodes are rows fiber_offsets[f]:fiber_offsets[f+1] of "
            "positions().")
        .def(
            "positions",
            [](const World& w, std::optional<py::array> out) -> py::array {
                const auto rows = py::ssize_t(w.totalNodeCount());
                if (!out) {
                    Array fresh({rows, py::ssize_t(3)});
                    copyPositions(w, fresh.mutable_data());
                    return fresh;
                }
                // Reusing one array saves the allocation and its page faults every frame.
                constexpr int kWritableC = py::array::c_style;
                if (!py::isinstance<py::array_t<double, kWritableC>>(*out) || out->ndim() != 2 ||
                    out->shape(0) != rows || out->shape(1) != 3 || !out->writeable()) {
                    throw std::invalid_argument(
                        "positions: out must be a writable C-contiguous float64 array of shape "
                        "(n_nodes, 3)");
                }
                copyPositions(w, static_cast<double*>(out->mutable_data()));
                return *out;
            },
            py::arg("out") = py::none(),
            "Every node's position, fiber after fiber, as an (n_nodes, 3) float64 array (m): a "
            "new one, or written into `out` (the same shape and dtype) and returned.")
        .def(
            "transmitted_moments",
            [](const World& w) {
                Array out(py::ssize_t(w.totalNodeCount()));
                double* o = out.mutable_data();
                for (FiberId f = 0; f < w.fiberCount(); ++f) {
                    for (int i = 0; i < w.nodeCount(f); ++i) *o++ = w.transmittedMoment(f, i);
                }
                return out;
            },
            "|M| = |F_T| L at every node (N m), eq. 12, as an (n_nodes,) array.")
        .def(
            "root_forces",
            [](const World& w) {
                Array out({py::ssize_t(w.fiberCount()), py::ssize_t(3)});
                double* o = out.mutable_data();
                for (FiberId f = 0; f < w.fiberCount(); ++f) {
                    const Vec3 r = w.rootForce(f);
                    *o++ = r.x;
                    *o++ = r.y;
                    *o++ = r.z;
                }
                return out;
            },
            "The force carried to each fiber's root (N), an (n_fibers, 3) array.")
        .def(
            "frames",
            [](const World& w) {
                Array out({py::ssize_t(w.totalNodeCount()), py::ssize_t(3), py::ssize_t(3)});
                double* o = out.mutable_data();
                for (FiberId f = 0; f < w.fiberCount(); ++f) {
                    for (int i = 0; i < w.nodeCount(f); ++i) {
                        const NodeFrame fr = w.nodeFrame(f, i);
                        for (const Vec3& v : {fr.tangent, fr.normal, fr.binormal}) {
                            *o++ = v.x;
                            *o++ = v.y;
                            *o++ = v.z;
                        }
                    }
                }
                return out;
            },
            "Every node's frame as an (n_nodes, 3, 3) array: rows tangent, normal, binormal.")
        .def("save_state", &World::saveState,
             "The motion now; restore_state(s) later gives the bits of an uninterrupted run.")
        .def("restore_state", &World::restoreState, py::arg("state"),
             "Back to a saved state (of this world, or of one with the same fibers). The field "
             "and the settings stay as they are now.")
        .def(
            "copy", [](const World& w) { return World(w); }, "A deep copy that steps as this one.")
        .def("__copy__", [](const World& w) { return World(w); })
        .def(
            "__deepcopy__", [](const World& w, py::dict) { return World(w); }, py::arg("memo"))
        .def_property_readonly(
            "field", [](World& w) -> FlowField& { return w.field(); },
            py::return_value_policy::reference_internal,
            "The flow field, editable between steps (a host moves a fish every step).")
        .def_property_readonly(
            "instruction_set",
            [](const World& w) { return std::string(nameOf(w.instructionSet())); },
            "The build of the solver's kernels the steps run with.")
        .def_property_readonly(
            "settings", [](const World& w) { return settingsDict(w.settings()); },
            "The settings as the scene format names them.")
        .def(
            "set_solver_mode",
            [](World& w, const std::string& mode) {
                w.setSolverMode(enumArgument<SolverMode>(mode, "mode"));
            },
            py::arg("mode"), "paper or dynamic, between steps; the fibers keep their shape.");
}
