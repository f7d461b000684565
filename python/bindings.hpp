// What the binding files share: NumPy conversions and argument checks. Errors are C++ exceptions
// that pybind11 turns into Python ones (std::invalid_argument -> ValueError, std::out_of_range ->
// IndexError), never an abort.
#pragma once

#include <anemone/anemone.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace anemone::python {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline Vec3 vec3Of(const std::vector<double>& v, const char* what) {
    if (v.size() != 3) throw std::invalid_argument(std::string(what) + ": expected 3 numbers");
    return {v[0], v[1], v[2]};
}

inline std::vector<double> listOf(Vec3 v) {
    return {v.x, v.y, v.z};
}

// An (n, 3) array of points as Vec3s.
inline std::vector<Vec3> pointsOf(const Array& points, const char* what) {
    if (points.ndim() != 2 || points.shape(1) != 3) {
        throw std::invalid_argument(std::string(what) + ": expected an (n, 3) array");
    }
    std::vector<Vec3> out(static_cast<std::size_t>(points.shape(0)));
    auto view = points.unchecked<2>();
    for (py::ssize_t i = 0; i < points.shape(0); ++i)
        out[std::size_t(i)] = {view(i, 0), view(i, 1), view(i, 2)};
    return out;
}

// Nodes of every fiber of a description.
inline std::size_t nodeTotal(const WorldDesc& desc) {
    std::size_t n = 0;
    for (const FiberDesc& f : desc.fibers) n += f.restNodes.size();
    return n;
}

template <class E>
E enumArgument(const std::string& name, const char* what) {
    if (auto value = parseName<E>(name)) return *value;
    throw std::invalid_argument(std::string(what) + ": expected " + choiceList<E>() + ", got \"" +
                                name + "\"");
}

// A NumPy array of `rows` x `columns` T over memory that `owner` keeps alive: no copy.
template <class T>
py::array_t<T> viewOf(const T* data, std::size_t rows, std::size_t columns, py::handle owner) {
    return py::array_t<T>({py::ssize_t(rows), py::ssize_t(columns)},
                          {py::ssize_t(columns * sizeof(T)), py::ssize_t(sizeof(T))}, data, owner);
}

/// The skin and the scenery meshes (geometry.cpp).
void bindGeometry(py::module_& m);
/// Run recordings and point caches (files.cpp).
void bindFiles(py::module_& m);
/// Worlds described in Python: WorldDesc and its builders (description.cpp).
void bindDescription(py::module_& m);

}  // namespace anemone::python
