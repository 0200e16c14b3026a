// Shared declarations of the sdfcloth Python module (_core): one bind function per unit, and
// the small numpy helpers the units share.
#pragma once

#include <sdfcloth/util/vec.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <string>
#include <vector>

namespace sdfcloth::python {

namespace py = pybind11;

void bindErrors(py::module_& m);     // errors.cpp
void bindMesh(py::module_& m);       // mesh.cpp
void bindGrid(py::module_& m);       // grid.cpp
void bindScene(py::module_& m);      // scene.cpp
void bindSimulation(py::module_& m); // simulation.cpp

/// Rethrows the Python exception a callback raised (stored while the GIL was released), if any.
void rethrowStored(py::object& stored);

/// A read-only (n, 3) float32 numpy view onto `data`, kept alive by `owner`.
py::array readOnlyView(const float* data, std::size_t rows, std::size_t cols, py::handle owner);
/// A read-only (n, 3) uint32 numpy view onto `data`, kept alive by `owner`.
py::array readOnlyView(const std::uint32_t* data, std::size_t rows, std::size_t cols, py::handle owner);

/// os.fspath(p) as a std::string: str, bytes-free path-likes (pathlib.Path).
inline std::string fspath(py::handle p) { return py::str(py::module_::import("os").attr("fspath")(p)); }

/// Checks that `a` is (n, 3) and returns n; throws sdfcloth::ValueError naming `what` otherwise.
std::size_t checkNx3(const py::array& a, const std::string& what);

/// (n, 3) float32 points from any array-like (copies only when not already C-contiguous float32).
using PointArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

} // namespace sdfcloth::python
