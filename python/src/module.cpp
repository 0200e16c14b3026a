// The sdfcloth._core extension module: the Python face of libsdfcloth (python/sdfcloth/ wraps
// it as the package `sdfcloth`). Each unit binds one module of the library.
#include "bindings.h"

#include <sdfcloth/util/errors.h>
#include <sdfcloth/version.h>

namespace sdfcloth::python {

void rethrowStored(py::object& stored)
{
    if (!stored) return;
    py::object e = std::move(stored);
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
    throw py::error_already_set();
}

namespace {
template <typename T>
py::array makeView(const T* data, std::size_t rows, std::size_t cols, py::handle owner)
{
    py::array_t<T> a({rows, cols}, {cols * sizeof(T), sizeof(T)}, data, owner);
    a.attr("setflags")(py::arg("write") = false);
    return std::move(a);
}
} // namespace

py::array readOnlyView(const float* data, std::size_t rows, std::size_t cols, py::handle owner)
{
    return makeView(data, rows, cols, owner);
}
py::array readOnlyView(const std::uint32_t* data, std::size_t rows, std::size_t cols, py::handle owner)
{
    return makeView(data, rows, cols, owner);
}

std::size_t checkNx3(const py::array& a, const std::string& what)
{
    if (a.ndim() != 2 || a.shape(1) != 3) {
        std::string shape = "(";
        for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
        shape += a.ndim() == 1 ? ",)" : ")";
        throw sdfcloth::ValueError(what + ": expected an (N, 3) array, got shape " + shape);
    }
    return std::size_t(a.shape(0));
}

} // namespace sdfcloth::python

PYBIND11_MODULE(_core, m)
{
    using namespace sdfcloth::python;
    m.doc() = "sdfcloth: bake meshes into OpenVDB level sets, query them, simulate XPBD cloth against them.";
    m.attr("__version__") = SDFCLOTH_VERSION_STRING;
    bindErrors(m);
    bindMesh(m);
    bindGrid(m);
    bindScene(m);
    bindSimulation(m);
}
