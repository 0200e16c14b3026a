// The Sdf interface: signed distance and its gradient at world points, one or many at a time.
//
// Conventions (every implementation): phi < 0 inside the solid, phi > 0 outside, in world
// units; the gradient is d(phi)/dx in world space and points away from the solid. Queries are
// const and thread-safe: any number of threads may sample one Sdf at once.
#pragma once

#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <limits>
#include <memory>
#include <string>

namespace sdfcloth {

/// How values between voxel centres are reconstructed.
enum class SdfInterpolation {
    /// Trilinear over the 2x2x2 voxels around the point; the gradient is the exact gradient of
    /// that interpolant (continuous inside a cell, jumps across cell faces). OpenVDB's
    /// BoxSampler value.
    Trilinear,
    /// Quadratic B-spline over the 3x3x3 voxels around the nearest voxel centre: C1 (value and
    /// gradient continuous everywhere), reproduces linear fields exactly, smooths curvature
    /// slightly (it approximates rather than interpolates). 27 reads instead of 8.
    TriquadraticBSpline,
};

/// Which copy of a baked grid VdbSdf queries read (sdf/vdb_sdf.h).
enum class VdbReadPath {
    /// A read-only NanoVDB copy (one linear buffer) built on construction: the fastest path
    /// measured (bench/bench_sdf_query), at the cost of a second copy of the grid in memory.
    NanoVdb,
    /// The OpenVDB tree itself through per-thread ValueAccessors: no extra memory.
    OpenVdb,
};

class SdfReader;

class Sdf {
public:
    virtual ~Sdf() = default;

    /// phi at world point p. The default evaluates wsValueAndGradient() and drops the
    /// gradient; shapes with a cheaper value-only path override it.
    virtual float wsValue(const Vec3f& p) const;
    /// phi at world point p, and its world-space gradient in *grad. Never NaN for finite p.
    virtual float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const = 0;

    /// Batched query, parallel over points (TBB) and deterministic.
    ///   points: (n, 3) world positions;
    ///   phi:    (n) output, or nullptr;
    ///   grad:   (n, 3) output, or nullptr.
    /// Implementations override this with a faster path than n single queries.
    virtual void wsSample(const Vec3f* points, std::size_t n, float* phi, Vec3f* grad) const;

    /// A reader for one thread's run of single queries (SdfReader), from shapes that can reuse
    /// work between nearby queries (a grid's tree path and leaf); null (the default) from
    /// shapes that keep nothing between queries: query the Sdf itself then. Loops over single
    /// queries ask once per block of work and take whichever they get.
    virtual std::unique_ptr<SdfReader> reader() const { return nullptr; }

    /// An upper bound of |grad phi| wherever phi > 0 (dimensionless). 1 for exact distances;
    /// an interpolated grid can exceed 1 (trilinear interpolation of distance samples has
    /// slope <= 1 per axis, so up to sqrt(3)). Culling and sweeps use it: outside the solid,
    /// phi changes by at most this times the distance between two points (both only look for
    /// phi <= thickness from above, so the bound is not needed inside).
    virtual float gradientBound() const { return 1.f; }

    /// No point's phi exceeds this, world units (the default: +infinity, for distances that
    /// grow without bound). A narrow-band grid saturates at its background, so no centre test
    /// (phi at an element's centre against gradientBound() times its radius) can pass for an
    /// element wider than that: culling samples no centre there and goes to wsBoxFloor.
    virtual float valueCeiling() const { return std::numeric_limits<float>::infinity(); }

    /// A lower bound of phi over the world box [world units] when the shape can show one of at
    /// least level: a value >= level with phi >= it at every point of the box. Any value below
    /// level (the default: -infinity) says nothing. An element inside the box cannot touch the
    /// shell phi < level, and stays clear of it while none of its points moves farther than
    /// (bound - level) / gradientBound(). The default knows no bound; culling first tries phi
    /// at the element's centre with gradientBound(), which holds for exact distances, so only
    /// shapes whose values saturate need this (VdbSdf: beyond the narrow band phi is a constant
    /// that no centre test can see past). Level is a hint: a shape may stop looking once it
    /// finds phi below it.
    virtual float wsBoxFloor(const BBox3f& wsBox, float level) const
    {
        (void)wsBox, (void)level;
        return -std::numeric_limits<float>::infinity();
    }
    /// True only if phi >= level at every point of the world box (wsBoxFloor). False says
    /// nothing.
    bool wsBoxAbove(const BBox3f& wsBox, float level) const { return wsBoxFloor(wsBox, level) >= level; }

    /// World box outside which the field is only known to be "far outside" (positive). Infinite
    /// for analytic shapes that extend everywhere.
    virtual BBox3f wsBounds() const = 0;

    /// One line naming the shape and its parameters, for logs and `--explain`.
    virtual std::string describe() const = 0;
};

using SdfPtr = std::shared_ptr<const Sdf>;

/// Single queries of one Sdf from one thread, keeping what consecutive queries can share: a
/// grid's reader keeps its tree path and last leaf, so queries close together in space (the
/// iterates of one closest-point search, neighbouring cloth elements) skip the tree descent.
/// Results are the Sdf's own queries' bits. Not thread-safe: one per task (Sdf::reader()); it
/// must not outlive its Sdf. Same conventions as Sdf (world units, phi < 0 inside). Small
/// (a few hundred bytes), made on the heap: one per block of work, not per query.
class SdfReader {
public:
    virtual ~SdfReader() = default;
    virtual float wsValue(const Vec3f& p) = 0;
    /// phi at p and its world-space gradient in *grad (not null).
    virtual float wsValueAndGradient(const Vec3f& p, Vec3f* grad) = 0;
};

} // namespace sdfcloth
