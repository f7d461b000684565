// What the binding files share: NumPy conversions and argument checks. Errors are C++ exceptions
// that pybind11 turns into Python ones (std::invalid_argument -> ValueError, std::out_of_range ->
// IndexError), never an abort.
#pragma once

#include <chrono>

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

/// A failed read or write of a file, raised as Python's OSError (what `open` raises), not as a
/// RuntimeError.
[[noreturn]] inline void raiseOSError(const std::string& message) {
    PyErr_SetString(PyExc_OSError, message.c_str());
    throw py::error_already_set();
}

/// Runs `work(k)` for k = 0 .. count - 1 with the GIL released, taking it back about every 50 ms
/// to let Python's signal handlers run: Ctrl-C raises KeyboardInterrupt out of a long call, and
/// what was done up to then stays done (the world is at the step where it stopped).
template <class Work>
void interruptibly(long long count, Work&& work) {
    using Clock = std::chrono::steady_clock;
    for (long long k = 0; k < count;) {
        {
            py::gil_scoped_release release;
            const Clock::time_point until = Clock::now() + std::chrono::milliseconds(50);
            do {
                work(k);
                ++k;
            } while (k < count && Clock::now() < until);
        }
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
}

/// A `threads` argument, refused outside SolverSettings::kThreadsRange.
inline int threadsArgument(int threads) {
    if (!SolverSettings::kThreadsRange.contains(threads)) {
        throw std::invalid_argument("threads = " + std::to_string(threads) +
                                    ": expected 0 (all cores) to " +
                                    std::to_string(SolverSettings::kThreadsRange.max));
    }
    return threads;
}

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

// ---- what World and WorldDesc share (description.cpp) ----------------------------------------

/// Settings from the keyword arguments World(...) and WorldDesc(...) take: any setting of the
/// table (anemone/settings.hpp) by its key, the rest at their defaults; each checked against the
/// range a scene file has (ValueError otherwise, TypeError for a key that is no setting).
WorldSettings settingsOf(const py::kwargs& keywords);
/// Every setting of the table by its key (enums by name, gravity as a list).
py::dict settingsDict(const WorldSettings& settings);

/// A fiber from add_fiber's arguments, checked (ValueError naming `what`).
FiberDesc fiberOf(const Array& nodes, const Array& radii, double stiffness, double exponent,
                  double density, double youngModulus, double thickness, const char* what);
#define ANEMONE_FIBER_ARGUMENTS                                                                   \
    py::arg("nodes"), py::arg("radii"), py::arg("stiffness") = 1.0, py::arg("exponent") = 2.0,    \
                                        py::arg("density") = 0.0, py::arg("young_modulus") = 1e6, \
                                        py::arg("thickness") = 0.0

/// The skin and the scenery meshes (geometry.cpp).
void bindGeometry(py::module_& m);
/// Run recordings and point caches (files.cpp).
void bindFiles(py::module_& m);
/// Worlds described in Python: WorldDesc and its builders (description.cpp).
void bindDescription(py::module_& m);

}  // namespace anemone::python
