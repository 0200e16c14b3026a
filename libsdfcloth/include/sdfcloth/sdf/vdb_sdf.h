// VdbSdf: an Sdf over a baked OpenVDB narrow-band level set.
#pragma once

#include <sdfcloth/sdf/sdf.h>

#include <openvdb/openvdb.h>

#include <memory>

namespace sdfcloth {

// SdfInterpolation and VdbReadPath are in sdf/sdf.h (scene files name them).

struct VdbSdfSettings {
    SdfInterpolation interpolation = SdfInterpolation::Trilinear;
    VdbReadPath readPath = VdbReadPath::NanoVdb;
};

/// An Sdf over an openvdb::FloatGrid holding signed distances in world units (a level set:
/// negative inside). Any linear (affine) transform is supported; frustum maps are refused.
///
/// Outside the narrow band values saturate at +-background (the grid's inactive values). The
/// gradient there is the gradient of the same interpolant, so it fades to exactly zero where
/// every voxel the interpolant reads is saturated (beyond the band, off the grid): callers
/// must treat |grad| ~ 0 as "no direction". It is never NaN, and neither is the value: grids
/// with non-finite voxel values are refused on construction.
class VdbSdf final : public Sdf {
public:
    /// Throws ValueError for a null grid, a non-linear transform or non-finite voxel values.
    explicit VdbSdf(openvdb::FloatGrid::ConstPtr grid, const VdbSdfSettings& settings = {});
    ~VdbSdf() override;
    VdbSdf(const VdbSdf&) = delete;
    VdbSdf& operator=(const VdbSdf&) = delete;

    float wsValue(const Vec3f& p) const override;
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    /// Parallel over blocks of points; each block has its own accessor, so coherent (sorted,
    /// cloth-like) input is markedly faster than random input.
    void wsSample(const Vec3f* points, std::size_t n, float* phi, Vec3f* grad) const override;
    /// World box of the active voxels (the narrow band).
    BBox3f wsBounds() const override;
    /// sqrt(3): per axis the interpolant's slope is at most one sample difference per voxel,
    /// which |grad| = 1 distance samples bound by 1 (the B-spline too: its weights sum to 1).
    float gradientBound() const override { return 1.7320508f; }
    std::string describe() const override;

    const openvdb::FloatGrid& grid() const;
    const VdbSdfSettings& settings() const;
    /// Edge length of a voxel in world units (the cube root of the voxel volume for
    /// non-uniform transforms).
    double voxelSize() const;
    /// The grid's background value (world units): what the value saturates to outside.
    float background() const;
    /// Bytes held by the query structures (the NanoVDB copy, if any), not the OpenVDB grid.
    std::size_t queryMemoryBytes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace sdfcloth
