// The C++ object behind sdfcloth.Grid: an OpenVDB float level set and, built on first use,
// the VdbSdf that samples it (shared with scene.cpp/simulation.cpp).
#pragma once

#include "bindings.h"

#include <sdfcloth/sdf/vdb_sdf.h>

#include <openvdb/openvdb.h>

#include <memory>
#include <mutex>

namespace sdfcloth::python {

struct PyGrid {
    openvdb::FloatGrid::Ptr grid;
    py::object bakeInfo = py::none(); ///< dict from bake(), None for loaded grids

    /// The sampler (NanoVDB read path, trilinear), built once; thread-safe.
    std::shared_ptr<const VdbSdf> sdf() const;

private:
    mutable std::once_flag mOnce;
    mutable std::shared_ptr<const VdbSdf> mSdf;
};

} // namespace sdfcloth::python
