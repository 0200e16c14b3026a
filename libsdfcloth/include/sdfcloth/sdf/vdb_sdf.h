// VdbSdf: an Sdf over a baked OpenVDB narrow-band level set.
#pragma once

#include <sdfcloth/sdf/sdf.h>

#include <openvdb/openvdb.h>

#include <cstdint>
#include <memory>
#include <string>

namespace sdfcloth {

// SdfInterpolation and VdbReadPath are in sdf/sdf.h (scene files name them).

struct VdbSdfSettings {
    SdfInterpolation interpolation = SdfInterpolation::Trilinear;
    VdbReadPath readPath = VdbReadPath::NanoVdb;
    /// Keep a far field: a coarse level set over the whole inside (OpenVDB's volumeToMesh of
    /// the band, then meshToVolume with an infinite interior band at a coarse voxel), read
    /// where the narrow band saturates inside, so a point deeper than the band still gets a
    /// distance and an outward gradient. Lazy: the load only scans the grid (which values
    /// saturate, whether the interior is closed); the field is built by the first query that
    /// reads a saturated-inside value (or by prepareFarField()), so a grid never queried that
    /// deep never pays for it. Results are the same bits either way. Grids without a closed
    /// interior get none (farField().note says why). false: never built.
    bool farField = true;
    /// Most coarse voxels the far field may hold over the band's index box: the coarse voxel
    /// is 4 fine voxels, or larger where the box would hold more (2^21 floats: <= 8 MB).
    std::size_t farFieldMaxVoxels = std::size_t(1) << 21;
    /// How far outside the surface the field must hold distances [m]: a grid whose exterior
    /// band (its background) is narrower than this plus half a voxel is widened on load, by
    /// whole voxels, with OpenVDB's dilateSdf (fast sweeping from the band's own values; the
    /// inside is left as it is). A collider sets its contact shell (thickness + margin), so
    /// the shell lies inside the band, where values are distances with a gradient, and the
    /// value floor can show an element to be above it. 0: the band as baked. No band is
    /// widened by more than 32 voxels; describe() says when one falls short.
    double minExteriorBandM = 0.0;
};

/// What VdbSdf built as its far field (VdbSdfSettings::farField).
struct VdbFarFieldInfo {
    bool built = false;
    /// The build ran (it runs at most once, lazily): built says whether it made a far field.
    bool attempted = false;
    int factor = 0;              ///< coarse voxel / fine voxel
    double voxelSize = 0.0;      ///< coarse voxel edge, world units
    std::uint64_t activeVoxels = 0;
    std::size_t memoryBytes = 0; ///< the coarse grid plus its NanoVDB copy, if any
    double buildMs = 0.0;        ///< wall time of the build, ms (informational; 0 until attempted)
    /// The max per-axis slope of the field where the far field enters (>= 1): gradientBound()
    /// is sqrt(3) times this.
    float slope = 1.f;
    /// The grid's value inside beyond the band (-background, or -(interior band) for a bake
    /// with a wider interior band): read values <= this are replaced by the far field.
    float saturatedValue = 0.f;
    /// Why none is there ("off", "empty grid", "not built yet: ...", ...); empty if built.
    std::string note;
};

/// The least active value of `grid` (its own units; +infinity when it has no active voxels).
/// One parallel pass over the active values.
float leastActiveValue(const openvdb::FloatGrid& grid);

/// What is wrong with `grid` as a collider's level set, when its data parse but mean something
/// else: empty ("has no active voxels: the collider would be nowhere"), an inverted sign (a
/// background <= 0: outside must be positive), or no inside (no value below 0: an unsigned
/// distance field). Empty when none of these holds. One pass over the active values.
std::string levelSetMeaningProblem(const openvdb::FloatGrid& grid);

/// An Sdf over an openvdb::FloatGrid holding signed distances in world units (a level set:
/// negative inside). Any linear (affine) transform with cubic voxels is supported (rotated,
/// translated); frustum maps and voxels that are not cubes are refused.
///
/// Outside the narrow band values saturate at +background (the grid's inactive values). The
/// gradient there is the gradient of the same interpolant, so it fades to exactly zero where
/// every voxel the interpolant reads is saturated (beyond the band, off the grid): callers
/// must treat |grad| ~ 0 as "no direction". It is never NaN, and neither is the value: grids
/// with non-finite voxel values are refused on construction.
///
/// Inside, with a far field (VdbSdfSettings::farField, on by default), every voxel value the
/// interpolant reads that is saturated (<= farField().saturatedValue, -background for
/// symmetric bands) is replaced by min(value, F), F the
/// far field (trilinear on its coarse grid) at that voxel's centre. The result is the same
/// interpolant (trilinear or B-spline, its exact gradient) over a grid whose interior keeps
/// getting deeper: unchanged where no saturated voxel is read (the band), continuous (C1 for
/// the B-spline) into the interior, monotone inward, gradient outward. Without a far field
/// the value saturates at -background inside as outside.
class VdbSdf final : public Sdf {
public:
    /// Throws ValueError for a null grid, a non-linear transform, voxels that are not cubes
    /// (naming their sizes) or non-finite voxel values.
    explicit VdbSdf(openvdb::FloatGrid::ConstPtr grid, const VdbSdfSettings& settings = {});
    ~VdbSdf() override;
    VdbSdf(const VdbSdf&) = delete;
    VdbSdf& operator=(const VdbSdf&) = delete;

    float wsValue(const Vec3f& p) const override;
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    /// Parallel over blocks of points; each block has its own accessor, so coherent (sorted,
    /// cloth-like) input is markedly faster than random input.
    void wsSample(const Vec3f* points, std::size_t n, float* phi, Vec3f* grad) const override;
    /// Keeps the read path's accessor and last leaf (and the far field's) between queries:
    /// a run of nearby single queries skips the tree descent each would pay alone.
    std::unique_ptr<SdfReader> reader() const override;
    /// From the voxel values themselves, whatever the band's width: the least of a floor (per
    /// 8^3 cell and per 2^3 block of every leaf, the least value there, built on construction
    /// in one pass over the leaves, 1/8 of the grid's leaf memory) over every voxel the
    /// interpolant reads in the box, which bounds the interpolant because it is a convex
    /// combination of those voxels; where that is below level and the box spans at most a few
    /// voxels per axis, the least of the trilinear interpolant over the box itself (exact: see
    /// the source), or of the B-spline's voxels.
    float wsBoxFloor(const BBox3f& wsBox, float level) const override;
    /// The largest voxel, tile or background value, padded for the round-off of the kernels'
    /// weighted sums; +infinity for a grid without a value floor.
    float valueCeiling() const override;
    /// World box of the active voxels (the narrow band).
    BBox3f wsBounds() const override;
    /// sqrt(3): per axis the interpolant's slope is at most one sample difference per voxel,
    /// which |grad| = 1 distance samples bound by 1 (the B-spline too: its weights sum to 1).
    /// This holds wherever phi > 0, which is all its users need (culling and sweeps look for
    /// phi <= thickness from above): the far field only changes cells that read a value
    /// saturated inside, and those are negative. Deeper inside the far field's slope can be
    /// steeper, by farField().slope (measured by its build); not included here, so the bound
    /// does not depend on whether, or when, the lazy build has run.
    float gradientBound() const override;
    std::string describe() const override;

    const openvdb::FloatGrid& grid() const;
    const VdbSdfSettings& settings() const;
    /// Edge length of a voxel in world units (the cube root of the voxel volume for
    /// non-uniform transforms).
    double voxelSize() const;
    /// The grid's background value (world units): what the value saturates to outside.
    float background() const;
    /// The background of the grid as given, before VdbSdfSettings::minExteriorBandM widened it
    /// (world units; the same as background() where it did not).
    float bakedBackground() const;
    /// Bytes held by the query structures (the NanoVDB copy, if any, the far field and the
    /// value floor of wsBoxFloor()), not the OpenVDB grid.
    std::size_t queryMemoryBytes() const;
    /// A snapshot of the far field's state (thread-safe: a build may be running).
    VdbFarFieldInfo farField() const;
    /// Whether the far field has been built (a query read deeper than the band, or
    /// prepareFarField() ran) and exists.
    bool farFieldBuilt() const;
    /// Builds the far field now if it may exist and is not built yet (what the first deep
    /// query would do); returns farField(). For timing and for callers that want the cost up
    /// front; queries do not need it.
    VdbFarFieldInfo prepareFarField() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace sdfcloth
