// How close a baked grid is to the exact distance of the mesh it came from.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <openvdb/openvdb.h>

#include <cstddef>
#include <cstdint>

namespace sdfcloth {

struct BakeAccuracySettings {
    std::size_t surfaceSamples = 20000; ///< random points on the triangles, area-weighted
    std::size_t bandSamples = 20000;    ///< random points in active voxels
    std::uint64_t seed = 1;             ///< the same seed gives the same samples and numbers
};

/// Errors of the grid's trilinear interpolant, in voxels, against the exact point-to-triangle
/// distance (MeshDistance, no OpenVDB code involved).
///  - surface: |phi| at points on the mesh (exact distance 0);
///  - band: | |phi(p)| - d(p) | at random points p of the active band whose exact distance d is
///    at least one voxel inside the band (so the interpolant never reads saturated voxels).
///    Magnitudes are compared: sign errors are counted separately, against the mesh's own
///    winding number (FastWindingNumber), in bandSignErrors.
struct BakeAccuracy {
    double surfaceMaxVoxels = 0, surfaceRmsVoxels = 0;
    double bandMaxVoxels = 0, bandRmsVoxels = 0;
    std::size_t surfaceSamples = 0, bandSamples = 0;
    std::size_t bandSignErrors = 0; ///< band points whose phi sign disagrees with |w| > 0.5
};

/// Deterministic for a given seed (independent of thread count).
BakeAccuracy measureBakeAccuracy(const TriMesh& mesh, openvdb::FloatGrid::ConstPtr grid,
                                 const BakeAccuracySettings& settings = {});

} // namespace sdfcloth
