// Grid (an OpenVDB level set: load, save, sample) and bake() (mesh -> Grid).
#include "bindings.h"
#include "grid_object.h"
#include "mesh_object.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/util/errors.h>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <optional>

namespace sdfcloth::python {

std::shared_ptr<const VdbSdf> PyGrid::sdf() const
{
    std::call_once(mOnce, [&] { mSdf = std::make_shared<const VdbSdf>(grid); });
    return mSdf;
}

namespace {

py::object metaValue(const openvdb::Metadata& meta)
{
    const std::string type = meta.typeName();
    if (type == "string") return py::str(static_cast<const openvdb::StringMetadata&>(meta).value());
    if (type == "bool") return py::bool_(static_cast<const openvdb::BoolMetadata&>(meta).value());
    if (type == "int32") return py::int_(static_cast<const openvdb::Int32Metadata&>(meta).value());
    if (type == "int64") return py::int_(static_cast<const openvdb::Int64Metadata&>(meta).value());
    if (type == "float") return py::float_(static_cast<const openvdb::FloatMetadata&>(meta).value());
    if (type == "double") return py::float_(static_cast<const openvdb::DoubleMetadata&>(meta).value());
    return py::str(meta.str());
}

py::array bboxArray(const openvdb::math::Vec3d& lo, const openvdb::math::Vec3d& hi)
{
    py::array_t<double> a({2, 3});
    double* p = a.mutable_data();
    for (int i = 0; i < 3; ++i) {
        p[i] = lo[i];
        p[3 + i] = hi[i];
    }
    return std::move(a);
}

/// (phi, grad) for (N, 3) points, GIL released during the query.
py::tuple sample(const PyGrid& g, const py::object& pointsIn)
{
    PointArray points = PointArray::ensure(pointsIn);
    if (!points) throw py::error_already_set();
    const std::size_t n = checkNx3(points, "Grid.sample: points");
    std::shared_ptr<const VdbSdf> sdf = g.sdf();
    py::array_t<float> phi(n);
    py::array_t<float> grad({n, std::size_t(3)});
    const Vec3f* p = reinterpret_cast<const Vec3f*>(points.data());
    float* phiOut = phi.mutable_data();
    Vec3f* gradOut = reinterpret_cast<Vec3f*>(grad.mutable_data());
    {
        py::gil_scoped_release nogil;
        sdf->wsSample(p, n, phiOut, gradOut);
    }
    return py::make_tuple(std::move(phi), std::move(grad));
}

/// Values of the grid's voxels at integer index coordinates (N, 3): the raw data, no interpolation.
py::array voxelValues(const PyGrid& g, const py::object& ijkIn)
{
    using IjkArray = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>;
    IjkArray ijk = IjkArray::ensure(ijkIn);
    if (!ijk) throw py::error_already_set();
    const std::size_t n = checkNx3(ijk, "Grid.voxel_values: ijk");
    py::array_t<float> out(n);
    const std::int32_t* c = ijk.data();
    float* o = out.mutable_data();
    {
        py::gil_scoped_release nogil;
        auto acc = g.grid->getConstAccessor();
        for (std::size_t i = 0; i < n; ++i) o[i] = acc.getValue(openvdb::Coord(c[3 * i], c[3 * i + 1], c[3 * i + 2]));
    }
    return std::move(out);
}

/// A ProgressCallback that calls a Python callable with the GIL held. Ctrl-C (a pending
/// signal) or an exception raised by the callable stops the bake; the exception is kept in
/// `stored` and re-raised once the bake has unwound.
ProgressCallback pythonProgress(py::handle callback, py::object* stored)
{
    // Handles, not objects: the std::function may be copied while the GIL is released, and
    // copying a handle touches no reference count. `callback` lives in bake()'s arguments.
    return [callback, stored](std::string_view stage, float fraction) -> bool {
        py::gil_scoped_acquire gil;
        if (*stored) return false;
        if (PyErr_CheckSignals() != 0) {
            py::error_already_set e;
            *stored = e.value();
            return false;
        }
        if (callback.is_none()) return true;
        try {
            py::object r = callback(py::str(stage.data(), stage.size()), fraction);
            return r.is_none() || bool(py::bool_(r));
        } catch (py::error_already_set& e) {
            *stored = e.value();
            return false;
        }
    };
}

std::shared_ptr<PyGrid> bake(py::object meshOrPath, std::optional<double> voxelSize, std::optional<int> resolution,
                             float band, std::optional<float> exteriorBand, std::optional<float> interiorBand,
                             const std::string& sign, std::optional<std::uint64_t> maxVoxels, py::object progress,
                             int threads)
{
    BakeSettings s;
    if (voxelSize && resolution) throw sdfcloth::ValueError("bake: give voxel_size or resolution, not both");
    if (voxelSize) {
        if (!(*voxelSize > 0.0) || !std::isfinite(*voxelSize)) {
            throw sdfcloth::ValueError("bake: voxel_size: must be > 0 and finite, got " + std::to_string(*voxelSize));
        }
        s.voxelSize = *voxelSize;
    }
    if (resolution) s.resolution = *resolution;
    s.exteriorBandVoxels = exteriorBand.value_or(band);
    s.interiorBandVoxels = interiorBand.value_or(band);
    s.sign = signMethodFromString(sign);
    if (maxVoxels) s.maxActiveVoxels = *maxVoxels;

    std::shared_ptr<PyMesh> mesh;
    std::string path;
    if (py::isinstance<PyMesh>(meshOrPath)) {
        mesh = meshOrPath.cast<std::shared_ptr<PyMesh>>();
    } else {
        path = fspath(meshOrPath);
    }

    py::object stored;
    s.progress = pythonProgress(progress, &stored);
    BakeResult r;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        py::gil_scoped_release nogil;
        std::optional<tbb::global_control> limit;
        if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        r = mesh ? bakeMesh(mesh->mesh, s, mesh->source == "<arrays>" ? std::string() : mesh->source)
                 : bakeMeshFile(path, s);
    } catch (const sdfcloth::InterruptedError&) {
        rethrowStored(stored); // the callback's own exception (or KeyboardInterrupt) wins
        throw;
    }
    rethrowStored(stored);
    (void)t0;

    auto g = std::make_shared<PyGrid>();
    g->grid = r.grid;
    py::dict info;
    info["sign_used"] = toString(r.signUsed);
    info["sign_reason"] = r.signReason;
    info["voxel_size"] = r.voxelSize;
    info["total_seconds"] = r.stats.totalSeconds;
    info["distance_seconds"] = r.stats.distanceSeconds;
    info["sign_seconds"] = r.stats.signSeconds;
    info["active_voxels"] = r.stats.activeVoxels;
    info["leaf_nodes"] = r.stats.leafNodes;
    info["memory_bytes"] = r.stats.memoryBytes;
    info["estimated_active_voxels"] = r.stats.estimatedActiveVoxels;
    info["mesh_report"] = py::cast(r.meshReport);
    g->bakeInfo = info;
    return g;
}

/// For python/bench_sample.py: the best of `repeats` timings (seconds) of the C++ batched query
/// on the same points, into preallocated C++ buffers (no Python, no numpy in the loop).
double benchCppSample(const PyGrid& g, const py::object& pointsIn, int repeats)
{
    PointArray points = PointArray::ensure(pointsIn);
    if (!points) throw py::error_already_set();
    const std::size_t n = checkNx3(points, "_bench_cpp_sample: points");
    std::shared_ptr<const VdbSdf> sdf = g.sdf();
    const Vec3f* p = reinterpret_cast<const Vec3f*>(points.data());
    std::vector<float> phi(n);
    std::vector<Vec3f> grad(n);
    py::gil_scoped_release nogil;
    double best = 1e30;
    for (int r = 0; r < std::max(1, repeats); ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        sdf->wsSample(p, n, phi.data(), grad.data());
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

} // namespace

void bindGrid(py::module_& m)
{
    py::class_<PyGrid, std::shared_ptr<PyGrid>>(
        m, "Grid",
        "A narrow-band level set (OpenVDB FloatGrid): signed distance in world units, negative inside. "
        "Sampling is trilinear (NanoVDB read path); outside the band values saturate at +-background and the "
        "gradient fades to zero.")
        .def_static(
            "load",
            [](py::object pathLike, const std::string& gridName) {
                const std::string path = fspath(pathLike);
                auto g = std::make_shared<PyGrid>();
                py::gil_scoped_release nogil;
                g->grid = readFloatGrid(path, gridName);
                return g;
            },
            py::arg("path"), py::arg("grid_name") = "",
            "Reads the float grid `grid_name` of a .vdb file (default: the first float grid by name, level sets first). "
            "Raises IoError or FormatError.")
        .def(
            "save",
            [](const PyGrid& g, py::object pathLike) {
                const std::string path = fspath(pathLike);
                py::gil_scoped_release nogil;
                writeVdb(path, {g.grid});
            },
            py::arg("path"), "Writes the grid to a .vdb file atomically (temp file + rename). Raises IoError.")
        .def("sample", &sample, py::arg("points"),
             "phi, grad = grid.sample(points): points (N, 3) world positions (any float array; float32 "
             "C-contiguous avoids a copy) -> phi (N,) float32 signed distance in world units and grad (N, 3) "
             "float32 world-space gradient. Vectorised, TBB-parallel, GIL released, deterministic.")
        .def("voxel_values", &voxelValues, py::arg("ijk"),
             "Stored values at integer voxel coordinates ijk (N, 3) -> (N,) float32 (no interpolation; "
             "inactive voxels give +-background).")
        .def_property_readonly("voxel_size", [](const PyGrid& g) { return g.grid->voxelSize()[0]; },
                               "Voxel edge length, world units.")
        .def_property_readonly("background", [](const PyGrid& g) { return g.grid->background(); },
                               "The value outside the band (world units): what phi saturates to.")
        .def_property_readonly("name", [](const PyGrid& g) { return g.grid->getName(); })
        .def_property_readonly("is_level_set",
                               [](const PyGrid& g) { return g.grid->getGridClass() == openvdb::GRID_LEVEL_SET; })
        .def_property_readonly("active_voxels", [](const PyGrid& g) { return g.grid->activeVoxelCount(); })
        .def_property_readonly("memory_bytes", [](const PyGrid& g) { return g.grid->memUsage(); })
        .def_property_readonly(
            "index_bounds",
            [](const PyGrid& g) {
                const openvdb::CoordBBox b = g.grid->evalActiveVoxelBoundingBox();
                py::array_t<std::int32_t> a({2, 3});
                std::int32_t* p = a.mutable_data();
                for (int i = 0; i < 3; ++i) {
                    p[i] = b.min()[i];
                    p[3 + i] = b.max()[i];
                }
                return a;
            },
            "(2, 3) int32: min and max voxel coordinates (inclusive) of the active voxels.")
        .def_property_readonly(
            "bounds",
            [](const PyGrid& g) {
                const openvdb::CoordBBox b = g.grid->evalActiveVoxelBoundingBox();
                const openvdb::math::Transform& t = g.grid->transform();
                const openvdb::BBoxd w = t.indexToWorld(openvdb::BBoxd(b.min().asVec3d() - 0.5, b.max().asVec3d() + 0.5));
                return bboxArray(w.min(), w.max());
            },
            "(2, 3) float64: world-space min and max corner of the active voxels' cells (the band).")
        .def_property_readonly(
            "metadata",
            [](const PyGrid& g) {
                py::dict d;
                for (auto it = g.grid->beginMeta(); it != g.grid->endMeta(); ++it) {
                    if (it->second) d[py::str(it->first)] = metaValue(*it->second);
                }
                return d;
            },
            "The grid's metadata as a dict (sdfcloth:* keys for baked grids; OpenVDB's own keys).")
        .def_readonly("bake_info", &PyGrid::bakeInfo,
                      "For a grid from bake(): dict with sign_used, sign_reason, voxel_size, timings (s), voxel "
                      "counts and mesh_report; None for a loaded grid.")
        .def("world_to_index",
             [](const PyGrid& g, const py::object& pointsIn) {
                 PointArray points = PointArray::ensure(pointsIn);
                 if (!points) throw py::error_already_set();
                 const std::size_t n = checkNx3(points, "Grid.world_to_index: points");
                 py::array_t<double> out({n, std::size_t(3)});
                 const float* p = points.data();
                 double* o = out.mutable_data();
                 for (std::size_t i = 0; i < n; ++i) {
                     const openvdb::Vec3d q = g.grid->worldToIndex(openvdb::Vec3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
                     for (int k = 0; k < 3; ++k) o[3 * i + k] = q[k];
                 }
                 return out;
             },
             py::arg("points"), "(N, 3) world positions -> (N, 3) float64 index-space coordinates.")
        .def("index_to_world",
             [](const PyGrid& g, const py::object& ijkIn) {
                 using D = py::array_t<double, py::array::c_style | py::array::forcecast>;
                 D ijk = D::ensure(ijkIn);
                 if (!ijk) throw py::error_already_set();
                 const std::size_t n = checkNx3(ijk, "Grid.index_to_world: ijk");
                 py::array_t<double> out({n, std::size_t(3)});
                 const double* p = ijk.data();
                 double* o = out.mutable_data();
                 for (std::size_t i = 0; i < n; ++i) {
                     const openvdb::Vec3d q = g.grid->indexToWorld(openvdb::Vec3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
                     for (int k = 0; k < 3; ++k) o[3 * i + k] = q[k];
                 }
                 return out;
             },
             py::arg("ijk"), "(N, 3) index-space coordinates -> (N, 3) float64 world positions.")
        .def("__repr__", [](const PyGrid& g) {
            return "Grid('" + g.grid->getName() + "', voxel_size=" + std::to_string(g.grid->voxelSize()[0]) +
                   ", active_voxels=" + std::to_string(g.grid->activeVoxelCount()) + ")";
        });

    m.def("bake", &bake, py::arg("mesh_or_path"), py::kw_only(), py::arg("voxel_size") = py::none(),
          py::arg("resolution") = py::none(), py::arg("band") = 3.f, py::arg("exterior_band") = py::none(),
          py::arg("interior_band") = py::none(), py::arg("sign") = "auto", py::arg("max_voxels") = py::none(),
          py::arg("progress") = py::none(), py::arg("threads") = 0,
          "Bakes a Mesh (or a mesh file path) into a level-set Grid named 'surface'. voxel_size (world units) "
          "or resolution (voxels along the longest bbox axis; default 256); band: narrow-band half-width in "
          "voxels (exterior_band/interior_band override each side); sign: 'auto', 'flood' or 'winding'; "
          "progress(stage, fraction) -> bool|None is called with the GIL held (return False to stop: "
          "InterruptedError); the bake itself runs with the GIL released.");
    m.def("_bench_cpp_sample", &benchCppSample, py::arg("grid"), py::arg("points"), py::arg("repeats") = 5,
          "Best-of-repeats seconds of the C++ batched query (VdbSdf::wsSample) on `points` (bench_sample.py).");
}

} // namespace sdfcloth::python
