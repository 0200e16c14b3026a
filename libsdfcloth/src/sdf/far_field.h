// Beyond a VdbSdf's narrow band: the far field, a coarse level set whose interior band fills the
// whole inside of a narrow-band grid, so queries deeper than the band still get a distance and a
// direction; and outside, the band widened to the reach its colliders need.
// Private to the sdf module (VdbSdf builds and reads it); the heavy OpenVDB tools
// (volumeToMesh, meshToVolume: precompiled in libopenvdb) are called from here only.
#pragma once

#include <openvdb/openvdb.h>

#include <cstddef>
#include <string>

namespace sdfcloth::detail {

struct FarFieldBuild {
    /// The coarse level set (transform: the fine one scaled by `factor`, so coarse index =
    /// fine index / factor), or null when the grid has no closed interior to fill.
    openvdb::FloatGrid::Ptr grid;
    int factor = 0; ///< coarse voxel / fine voxel
    /// Max per-axis slope (world units per world unit) between a fine voxel and a neighbour
    /// whose saturated value the far field replaces, and between far-field values one fine
    /// voxel apart: the interpolant's |grad| is at most sqrt(3) times max(1, this).
    float slope = 1.f;
    /// The value the grid saturates to inside (its inactive negative value: -background, or
    /// -(interior band) for asymmetric bands); queries replace values <= this. 0 if none.
    float saturatedValue = 0.f;
    /// Why there is no far field ("empty grid", ...), empty when there is one.
    std::string reason;
};

/// The cheap part of the build (one pass over the leaves and tiles, no allocation): the value
/// the grid saturates to inside, or why no far field can be built (same reasons and wording as
/// buildFarField's first checks). A lazy far field runs this on load, so that it knows which
/// read values would need the far field without building it.
struct FarFieldScan {
    float saturatedValue = 0.f; ///< as FarFieldBuild::saturatedValue; < 0 when reason is empty
    std::string reason;         ///< empty: buildFarField may succeed
};
FarFieldScan scanFarField(const openvdb::FloatGrid& fine);

/// Builds the far field of `fine` (a level set: phi < 0 inside, positive background), with at
/// most `maxVoxels` coarse voxels over the fine grid's active index box (picks the factor, 4 at
/// least). Never throws for a grid without a closed interior: returns a null grid and why.
FarFieldBuild buildFarField(const openvdb::FloatGrid& fine, std::size_t maxVoxels);

/// `grid` with its exterior band `voxels` voxels wider: the new voxels' distances from
/// OpenVDB's dilateSdf (fast sweeping of the eikonal equation from the band's values, outside
/// only), clamped to the new width, which becomes the background; the given voxels and the
/// inside's inactive value are kept bit for bit.
openvdb::FloatGrid::Ptr widenExteriorBand(const openvdb::FloatGrid& grid, int voxels);

} // namespace sdfcloth::detail
