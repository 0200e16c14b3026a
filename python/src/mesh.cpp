// Mesh: a triangle mesh (sdfcloth::TriMesh) and its validation report, from a file
// (load_mesh) or from numpy arrays.
#include "bindings.h"
#include "mesh_object.h"

#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/util/errors.h>

#include <pybind11/stl.h>

#include <cstring>

namespace sdfcloth::python {

namespace {

py::dict reportDict(const MeshReport& r)
{
    py::dict d;
    d["vertices"] = r.vertices;
    d["triangles"] = r.triangles;
    d["non_finite_vertices"] = r.nonFiniteVertices;
    d["out_of_range_triangles"] = r.outOfRangeTriangles;
    d["degenerate_triangles"] = r.degenerateTriangles;
    d["boundary_edges"] = r.boundaryEdges;
    d["non_manifold_edges"] = r.nonManifoldEdges;
    d["inconsistent_edges"] = r.inconsistentEdges;
    d["has_errors"] = r.hasErrors();
    d["watertight"] = r.isWatertight();
    return d;
}

} // namespace

std::shared_ptr<PyMesh> PyMesh::fromArrays(const py::object& vertices, const py::object& triangles)
{
    PointArray v = PointArray::ensure(vertices);
    if (!v) throw py::error_already_set();
    using IndexArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
    IndexArray t = IndexArray::ensure(triangles);
    if (!t) throw py::error_already_set();
    const std::size_t nv = checkNx3(v, "Mesh: vertices");
    const std::size_t nt = checkNx3(t, "Mesh: triangles");
    auto mesh = std::make_shared<PyMesh>();
    mesh->source = "<arrays>";
    mesh->mesh.positions.resize(nv);
    if (nv) std::memcpy(static_cast<void*>(mesh->mesh.positions.data()), v.data(), nv * sizeof(Vec3f));
    mesh->mesh.triangles.resize(nt);
    const std::int64_t* ti = t.data();
    for (std::size_t i = 0; i < nt * 3; ++i) {
        const std::int64_t k = ti[i];
        // Negative or too large: an index validateMesh() reports as out of range.
        mesh->mesh.triangles[i / 3][i % 3] =
            (k < 0 || k > std::int64_t(0xffffffffu)) ? 0xffffffffu : std::uint32_t(k);
    }
    mesh->report = validateMesh(mesh->mesh);
    return mesh;
}

void bindMesh(py::module_& m)
{
    py::class_<MeshReport>(m, "MeshReport",
                           "What validation found in a mesh: counts of errors (the mesh cannot be baked) and "
                           "warnings (flood-fill signs may be wrong).")
        .def_readonly("vertices", &MeshReport::vertices)
        .def_readonly("triangles", &MeshReport::triangles)
        .def_readonly("non_finite_vertices", &MeshReport::nonFiniteVertices,
                      "Vertices with a NaN or infinite coordinate (error).")
        .def_readonly("out_of_range_triangles", &MeshReport::outOfRangeTriangles,
                      "Triangles with an index >= vertices (error).")
        .def_readonly("degenerate_triangles", &MeshReport::degenerateTriangles,
                      "Triangles with a repeated index or (near) zero area (warning).")
        .def_readonly("boundary_edges", &MeshReport::boundaryEdges, "Edges used by one triangle: holes.")
        .def_readonly("non_manifold_edges", &MeshReport::nonManifoldEdges, "Edges used by three or more triangles.")
        .def_readonly("inconsistent_edges", &MeshReport::inconsistentEdges,
                      "Manifold edges whose two triangles traverse them the same way (flipped orientation).")
        .def_property_readonly("has_errors", &MeshReport::hasErrors)
        .def_property_readonly("watertight", &MeshReport::isWatertight,
                               "Closed, two-manifold, consistently oriented: flood-fill signs are reliable.")
        .def_property_readonly("summary", &MeshReport::summary, "One line per finding.")
        .def("as_dict", &reportDict, "The counts and flags as a dict.")
        .def("__repr__", [](const MeshReport& r) {
            return "MeshReport(vertices=" + std::to_string(r.vertices) + ", triangles=" +
                   std::to_string(r.triangles) + ", watertight=" + (r.isWatertight() ? "True" : "False") + ")";
        });

    py::class_<PyMesh, std::shared_ptr<PyMesh>>(
        m, "Mesh", "A triangle mesh in world units, validated on construction (see .report).")
        .def(py::init(&PyMesh::fromArrays), py::arg("vertices"), py::arg("triangles"),
             "Mesh from arrays: vertices (N, 3) float (copied as float32), triangles (M, 3) integer indices "
             "(copied as uint32), counter-clockwise seen from outside.")
        .def_property_readonly(
            "vertices",
            [](py::object self) {
                const PyMesh& me = self.cast<const PyMesh&>();
                return readOnlyView(&me.mesh.positions.data()->x, me.mesh.positions.size(), 3, self);
            },
            "(N, 3) float32 vertex positions, world units. A read-only view (no copy).")
        .def_property_readonly(
            "triangles",
            [](py::object self) {
                const PyMesh& me = self.cast<const PyMesh&>();
                return readOnlyView(me.mesh.triangles.data()->data(), me.mesh.triangles.size(), 3, self);
            },
            "(M, 3) uint32 vertex indices per triangle. A read-only view (no copy).")
        .def_readonly("report", &PyMesh::report, "The validation report (MeshReport).")
        .def_readonly("source", &PyMesh::source, "The file it was loaded from, or '<arrays>'.")
        .def_property_readonly("bounds",
                               [](const PyMesh& me) {
                                   const BBox3f b = me.mesh.bounds();
                                   py::array_t<float> a({2, 3});
                                   float* p = a.mutable_data();
                                   for (int i = 0; i < 3; ++i) {
                                       p[i] = b.min[i];
                                       p[3 + i] = b.max[i];
                                   }
                                   return a;
                               },
                               "(2, 3) float32: min and max corner of the finite vertices, world units.")
        .def("save_obj", [](const PyMesh& me, py::object path) { saveMeshObj(fspath(path), me.mesh); },
             py::arg("path"), "Writes a Wavefront OBJ (v/f lines) atomically.")
        .def("__repr__", [](const PyMesh& me) {
            return "Mesh(" + std::to_string(me.mesh.positions.size()) + " vertices, " +
                   std::to_string(me.mesh.triangles.size()) + " triangles, source='" + me.source + "')";
        });

    m.def(
        "load_mesh",
        [](py::object pathLike, bool joinIdenticalVertices) {
            const std::string path = fspath(pathLike);
            MeshLoadSettings s;
            s.joinIdenticalVertices = joinIdenticalVertices;
            auto mesh = std::make_shared<PyMesh>();
            mesh->source = path;
            {
                py::gil_scoped_release nogil;
                mesh->mesh = loadMesh(path, s);
                mesh->report = validateMesh(mesh->mesh);
            }
            return mesh;
        },
        py::arg("path"), py::arg("join_identical_vertices") = true,
        "Loads every triangle of a mesh file (OBJ, STL, PLY, OFF, glTF or GLB) and validates "
        "it. Raises IoError (missing/unreadable) or FormatError (empty, truncated, garbage, no triangles).");
    m.def("supported_mesh_extensions", &supportedMeshExtensions);
}

} // namespace sdfcloth::python
