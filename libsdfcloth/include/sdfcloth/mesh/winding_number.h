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
    /// Barill's accuracy parameter beta: a node's dipole expansion is used when the query is
    /// farther than beta times the node's radius from the node's centre. Larger is slower and
    /// more accurate; 2 is the paper's default.
    float beta = 2.f;
    /// Triangles per leaf of the tree.
    int leafSize = 8;
};

/// Fast winding number: a BVH over the triangles with a second-order dipole (Taylor) expansion
/// per node. Built once, queried from any number of threads (queries are const and lock-free).
class FastWindingNumber {
public:
    explicit FastWindingNumber(const TriMesh& mesh, const WindingNumberSettings& settings = {});
    ~FastWindingNumber();
    FastWindingNumber(FastWindingNumber&&) noexcept;
    FastWindingNumber& operator=(FastWindingNumber&&) noexcept;

    /// Approximate winding number at world point p.
    float operator()(const Vec3f& p) const;
    /// Winding number at each of the n points (parallel over points).
    void evaluate(const Vec3f* points, float* out, std::size_t n) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace sdfcloth
