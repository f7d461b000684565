// The module's geometry: the skin (what the renderer draws of every fiber) and the scenery meshes
// (terrain, rocks, fish). Arrays are float32 and laid out for upload as
// they are: Blender's foreach_set, three.js buffers, a GPU.
#include <anemone/scene.hpp>
#include <anemone/scenery.hpp>
#include <anemone/skin.hpp>

#include <pybind11/stl.h>

#include "bindings.hpp"

#include <cmath>

namespace anemone::python {
namespace {

// A skin and what stays fixed about it: the vertex colours, from each fiber's look.
struct Skin {
    Skin(const World& world, int ringVertices)
        : builder(world, {ringVertices, 0}),
          mesh(builder.build(world)),
          colours(skin::vertexColours(world, mesh)) {}
    skin::SkinBuilder builder;
    skin::Mesh mesh;
    std::vector<glm::vec3> colours;
};

template <class T, int N>
py::array_t<float> vectorsView(const std::vector<glm::vec<N, T>>& values, py::handle owner) {
    return viewOf(values.empty() ? nullptr : &values[0].x, values.size(), N, owner);
}

// A mesh as a dict of arrays. Scenery meshes are made once, so these are copies (viewOf with no
// owner copies).
py::dict meshDict(const scenery::ColouredMesh& mesh) {
    return py::dict(py::arg("positions") = vectorsView(mesh.positions, py::handle()),
                    py::arg("normals") = vectorsView(mesh.normals, py::handle()),
                    py::arg("colours") = vectorsView(mesh.colours, py::handle()),
                    py::arg("triangles") =
                        viewOf(mesh.indices.data(), mesh.indices.size() / 3, 3, py::handle()));
}

}  // namespace

void bindGeometry(py::module_& m) {
    py::class_<Skin>(m, "Skin",
                     "The skin of every fiber of a world (what the renderer draws): tubes with "
                     "domed tips, anemone columns closed by their disc, seagrass ribbons. Its "
                     "arrays are views, not copies: update() rewrites positions and normals in "
                     "place, so read them after it (copy them to keep a frame).")
        .def(py::init<const World&, int>(), py::arg("world"), py::arg("ring_vertices") = 8,
             "Builds the skin of the world's current shape, `ring_vertices` (>= 3) around a tube.")
        .def(
            "update",
            [](Skin& s, const World& world) {
                py::gil_scoped_release release;  // the builder refuses a world of other fibers
                s.builder.update(world, s.mesh);
            },
            py::arg("world"), "Rewrites positions and normals for the world's current shape.")
        .def_property_readonly(
            "positions",
            [](py::object self) { return vectorsView(self.cast<Skin&>().mesh.positions, self); },
            "(n_vertices, 3) float32, m")
        .def_property_readonly(
            "normals",
            [](py::object self) { return vectorsView(self.cast<Skin&>().mesh.normals, self); },
            "(n_vertices, 3) float32, unit")
        .def_property_readonly(
            "uvs", [](py::object self) { return vectorsView(self.cast<Skin&>().mesh.uvs, self); },
            "(n_vertices, 2) float32: u around (0..1), v along (0 at the root, 1 at the tip)")
        .def_property_readonly(
            "colours",
            [](py::object self) { return vectorsView(self.cast<Skin&>().colours, self); },
            "(n_vertices, 3) float32, linear RGB, from each fiber's look")
        .def_property_readonly(
            "triangles",
            [](py::object self) {
                const auto& indices = self.cast<Skin&>().mesh.indices;
                return viewOf(indices.data(), indices.size() / 3, 3, self);
            },
            "(n_triangles, 3) uint32 vertex indices, counter-clockwise seen from outside")
        .def_property_readonly(
            "fiber_ranges",
            [](py::object self) {
                const auto& fibers = self.cast<Skin&>().mesh.fibers;
                static_assert(sizeof(skin::Mesh::Range) == 4 * sizeof(std::uint32_t));
                return viewOf(fibers.empty() ? nullptr : &fibers[0].firstVertex, fibers.size(), 4,
                              self);
            },
            "(n_fibers, 4) uint32 per fiber: first vertex, vertex count, first index, index "
            "count (indices count triangle corners)");

    m.def(
        "terrain_mesh",
        [](const World& world, int stride) -> py::object {
            if (stride < 1) throw std::invalid_argument("terrain_mesh: stride >= 1");
            if (!world.obstacles().terrain) return py::none();
            // Priced before it is built: 36 bytes a vertex, twice (the mesh and the arrays), and
            // 24 bytes of indices a vertex, against the process's memory budget.
            const Terrain& terrain = *world.obstacles().terrain;
            const double vertices = std::ceil(double(terrain.countX) / stride) *
                                    std::ceil(double(terrain.countY) / stride);
            const double bytes = vertices * (2.0 * 36.0 + 2.0 * 24.0);
            if (bytes > double(defaultMemoryBudget())) {
                throw std::invalid_argument(
                    "terrain_mesh: " + std::to_string(static_cast<long long>(vertices)) +
                    " vertices need more than the memory budget; pass a larger stride");
            }
            scenery::ColouredMesh mesh;
            {
                py::gil_scoped_release release;
                mesh = scenery::terrainMesh(terrain, stride);
            }
            return meshDict(mesh);
        },
        py::arg("world"), py::arg("stride") = 1,
        "The sea floor as a dict of float32 arrays positions, normals, colours (n, 3) and uint32 "
        "triangles (t, 3), every `stride`-th height sample; None when the world has no terrain.");
    m.def(
        "rock_meshes",
        [](const World& world, int subdivisions) {
            if (subdivisions < 0 || subdivisions > 7)
                throw std::invalid_argument("rock_meshes: subdivisions 0..7");
            py::list out;
            for (const Rock& rock : world.obstacles().rocks)
                out.append(meshDict(scenery::rockMesh(rock, subdivisions)));
            return out;
        },
        py::arg("world"), py::arg("subdivisions") = 4,
        "Every rock as a mesh dict (as terrain_mesh), in the world's coordinates: the surface "
        "the fibers collide with.");
    m.def(
        "fish_mesh",
        [](const World& world, std::size_t carrier) -> py::object {
            const FlowField& field = world.field();
            if (carrier >= field.carriers.size())
                throw py::index_error("fish_mesh: no such carrier");
            const Carrier::Look& look = field.carriers[carrier].look;
            const double length = scenery::fishLength(look, world);
            if (length <= 0.0) return py::none();
            scenery::ColouredMesh mesh = scenery::fishMesh(look);
            for (glm::vec3& p : mesh.positions) p *= float(length);
            return meshDict(mesh);
        },
        py::arg("world"), py::arg("carrier"),
        "Carrier `carrier`'s fish as a mesh dict in its own frame (x forward, y left, z up), at "
        "its drawn length; None when it is not drawn.");
}

}  // namespace anemone::python
