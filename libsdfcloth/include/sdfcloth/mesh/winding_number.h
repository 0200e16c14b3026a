// Generalized winding numbers (Jacobson et al. 2013) for inside/outside of meshes that are not
// watertight, with the fast hierarchical approximation of Barill et al. 2018.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <memory>

namespace sdfcloth {

/// Exact generalized winding number of the mesh at p: the sum of the signed solid angles of
/// all triangles over 4 pi. ~1 inside a closed outward-oriented mesh, ~0 outside, in between
/// near holes. O(T) per query: a reference, not for bulk use.
double exactWindingNumber(const TriMesh& mesh, const Vec3f& p);

struct WindingNumberSettings {
    /// Barill's accuracy parameter beta: a node's far-field expansion is used when the query
    /// is farther than beta times the node's radius from the node's centre. Larger is slower and
    /// more accurate; 2 is the paper's default.
    float beta = 2.f;
    /// Triangles per leaf of the tree (clamped to >= 1).
    int leafSize = 8;
    /// Order of each node's far-field Taylor expansion, numbered as in Barill et al. and
    /// libigl's fast_winding_number, clamped to [0, 2]:
    ///   0: the dipole, the area-weighted normal sum N = sum a_t n_t;
    ///   1: adds the first moments C = sum a_t (c_t - p~) (x) n_t (c_t: triangle centroid);
    ///   2: adds each triangle's exact second moment, integral (x - p~)(x - p~)^T n_t dA.
    /// On a smooth surface terms 1 and 2 are of the same order in the node size (a curved
    /// patch's first moment is O(curvature h^2)), so order 1 alone gains little over 0; order
    /// 2 is the paper's choice and the default, about 10x more accurate than 0 at beta = 2.
    int order = 2;
};

/// Fast winding number: a BVH over the triangles with a Taylor (dipole) expansion of the
/// solid-angle kernel per node (Barill, Dickson, Schmidt, Levin, Jacobson 2018, "Fast Winding
/// Numbers for Soups and Clouds"). Built once, queried from any number of threads (queries are
/// const and lock-free). The build is deterministic: the same mesh and settings give the same
/// tree and bit-identical answers whatever the number of threads. Triangles with out-of-range
/// indices or non-finite corners are ignored, as in exactWindingNumber().
class FastWindingNumber {
public:
    explicit FastWindingNumber(const TriMesh& mesh, const WindingNumberSettings& settings = {});
    ~FastWindingNumber();
    FastWindingNumber(FastWindingNumber&&) noexcept;
    FastWindingNumber& operator=(FastWindingNumber&&) noexcept;

    /// Approximate winding number at world point p.
    float operator()(const Vec3f& p) const;
    /// |operator()(p)| > 0.5 (|w|, so an inside-out mesh, w ~ -1 inside, is still solid),
    /// decided about 2.4x faster on average: a cheap pass (beta 1.25) settles every point whose
    /// |w| is farther than 0.3 from 0.5 (all but those near holes and open edges); only the
    /// rest are evaluated at the full beta.
    bool isInside(const Vec3f& p) const;
    /// Winding number at each of the n points (parallel over points).
    void evaluate(const Vec3f* points, float* out, std::size_t n) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace sdfcloth
