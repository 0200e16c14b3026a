// The C++ object behind sdfcloth.Mesh (shared with grid.cpp, whose bake() takes one).
#pragma once

#include "bindings.h"

#include <sdfcloth/mesh/tri_mesh.h>
#include <sdfcloth/mesh/validate.h>

#include <memory>
#include <string>

namespace sdfcloth::python {

struct PyMesh {
    TriMesh mesh;
    MeshReport report;
    std::string source; ///< the file it came from, or "<arrays>"

    static std::shared_ptr<PyMesh> fromArrays(const py::object& vertices, const py::object& triangles);
};

} // namespace sdfcloth::python
