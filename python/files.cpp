// The module's file writers: run recordings in `anemone simulate`'s layout (shards of a
// distributed bake are these) and point caches. Both write in full or not at all: nothing reaches
// the target before commit(); a bad layout raises ValueError, a failed write OSError, and either
// leaves the target untouched.
#include <anemone/point_cache.hpp>
#include <anemone/simulation_file.hpp>

#include <climits>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"

namespace anemone::python {

void bindFiles(py::module_& m) {
    m.def(
        "_simulation_header",
        [](const py::buffer& data) {
            const py::buffer_info info = data.request();
            if (info.ndim != 1 || info.itemsize != 1 || info.strides[0] != 1)
                throw std::invalid_argument("_simulation_header: a contiguous byte buffer");
            std::string error;
            const auto header = readSimulationHeader(
                {static_cast<const unsigned char*>(info.ptr), std::size_t(info.size)}, error);
            if (!header) throw std::invalid_argument(error);
            return py::dict(py::arg("node_counts") = header->nodeCounts,
                            py::arg("node_count") = header->nodeCount,
                            py::arg("frame_count") = header->frameCount,
                            py::arg("time_step") = header->timeStep,
                            py::arg("frames_offset") = header->framesOffset);
        },
        py::arg("data"),
        "The checked header of a whole binary recording (read_simulation's core); ValueError "
        "says what is wrong.");
    m.def(
        "_bake_manifest",
        [](const std::string& text) {
            std::string error;
            const auto manifest = readBakeManifest(text, error);
            if (!manifest) throw std::invalid_argument(error);
            py::list shards;
            for (const BakeManifest::Shard& shard : manifest->shards)
                shards.append(
                    py::dict(py::arg("file") = shard.file, py::arg("fibers") = shard.fibers));
            return py::dict(py::arg("fiber_count") = manifest->fiberCount,
                            py::arg("node_count") = manifest->nodeCount,
                            py::arg("frame_count") = manifest->frameCount,
                            py::arg("time_step") = manifest->timeStep, py::arg("shards") = shards);
        },
        py::arg("text"),
        "A bake manifest's checked contents (read_bake's core); ValueError names the key that "
        "is wrong.");

    py::class_<SimulationFileWriter>(
        m, "SimulationWriter",
        "Writes node positions frame by frame in the layout of `anemone simulate --out` "
        "(docs/simulate-format.md): binary, or CSV for a name ending in .csv.")
        .def(py::init([](const std::filesystem::path& path, std::vector<int> nodeCounts,
                         std::uint32_t frameCount, double timeStep) {
                 if (const auto problem = SimulationFileWriter::layoutProblem(nodeCounts))
                     throw std::invalid_argument("SimulationWriter: " + *problem);
                 auto writer = std::make_unique<SimulationFileWriter>(
                     path, SimulationFileWriter::formatFor(path), std::move(nodeCounts), frameCount,
                     timeStep);
                 if (!writer->ok()) raiseOSError(path.string() + ": " + writer->error());
                 return writer;
             }),
             py::arg("path"), py::arg("node_counts"), py::arg("frame_count"), py::arg("time_step"),
             "A recording of fibers with `node_counts` nodes each, of exactly `frame_count` "
             "frames of a run stepped by `time_step` s.")
        .def(
            "frame",
            [](SimulationFileWriter& w, std::uint64_t step, double time, const Array& positions) {
                if (positions.ndim() != 2 || positions.shape(1) != 3)
                    throw std::invalid_argument("SimulationWriter.frame: an (n_nodes, 3) array");
                const std::span<const Vec3> nodes(reinterpret_cast<const Vec3*>(positions.data()),
                                                  std::size_t(positions.shape(0)));
                if (nodes.size() != w.nodeCount()) {
                    throw std::invalid_argument(
                        fmt::format("SimulationWriter.frame: {} nodes for a recording of {}",
                                    nodes.size(), w.nodeCount()));
                }
                if (!w.frame(step, time, nodes))
                    raiseOSError("SimulationWriter.frame: " + w.error());
            },
            py::arg("step"), py::arg("time"), py::arg("positions"),
            "One frame: solver step `step` at `time` s, every node's position ((n_nodes, 3) "
            "float64, m), fiber by fiber.")
        .def(
            "commit",
            [](SimulationFileWriter& w) {
                std::string error;
                if (!w.commit(error)) raiseOSError("SimulationWriter.commit: " + error);
            },
            "Puts the file in place; every announced frame must have been written.");

    py::class_<PointCacheWriter>(
        m, "PointCacheWriter",
        "Writes a mesh's vertices frame by frame as a PC2 point cache (Blender's Mesh Cache "
        "modifier, 3ds Max, Houdini), in full or not at all: nothing reaches `path` before "
        "commit().")
        .def(py::init([](const std::filesystem::path& path, std::uint32_t vertexCount,
                         float startFrame, float sampleRate) {
                 if (vertexCount > std::uint32_t(INT32_MAX))
                     throw std::invalid_argument(
                         "PointCacheWriter: vertex_count: PC2 counts at most 2147483647");
                 auto writer =
                     std::make_unique<PointCacheWriter>(path, vertexCount, startFrame, sampleRate);
                 if (!writer->ok()) raiseOSError(path.string() + ": " + writer->error());
                 return writer;
             }),
             py::arg("path"), py::arg("vertex_count"), py::arg("start_frame") = 0.0f,
             py::arg("sample_rate") = 1.0f)
        .def(
            "append",
            [](PointCacheWriter& w,
               const py::array_t<float, py::array::c_style | py::array::forcecast>& xyz) {
                if (std::size_t(xyz.size()) != 3 * std::size_t(w.vertexCount())) {
                    throw std::invalid_argument(fmt::format(
                        "PointCacheWriter.append: a frame of {} floats for a cache of {} "
                        "vertices (wants {})",
                        xyz.size(), w.vertexCount(), 3 * std::size_t(w.vertexCount())));
                }
                if (!w.append(std::span<const float>(xyz.data(), std::size_t(xyz.size()))))
                    raiseOSError("PointCacheWriter.append: " + w.error());
            },
            py::arg("positions"), "One frame: (vertex_count, 3) positions, m.")
        .def(
            "commit",
            [](PointCacheWriter& w) {
                std::string error;
                if (!w.commit(error)) raiseOSError("PointCacheWriter.commit: " + error);
            },
            "Writes the header's frame count and puts the file in place.")
        .def_property_readonly("frame_count", &PointCacheWriter::sampleCount)
        .def_property_readonly("vertex_count", &PointCacheWriter::vertexCount);
}

}  // namespace anemone::python
