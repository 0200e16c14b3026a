// MeshSdf: the exact signed distance of a triangle mesh, the reference a baked grid is measured
// against (true-surface penetration, bake accuracy). Shares no code with OpenVDB or the bake.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>
#include <sdfcloth/mesh/winding_number.h>
#include <sdfcloth/sdf/sdf.h>

#include <memory>

namespace sdfcloth {

/// |phi| is the exact distance to the closest triangle (mesh/distance.h, an AABB tree); the
/// sign is the fast generalized winding number's (Barill et al. 2018): negative where
/// |w| > 0.5, so meshes with holes or flipped patches still get a sensible inside. The gradient
/// is (p - closest point) / distance, signed; on the surface itself (distance < 1e-7 of the
/// mesh's size) it is the closest triangle's unit normal. |grad| = 1: gradientBound() is 1.
/// A reference, not a collider for speed: a query costs a tree descent plus a winding number
/// (microseconds, tens of times a grid read).
class MeshSdf final : public Sdf {
public:
    /// Throws ValueError for a mesh without a single valid (finite, in-range, non-degenerate)
    /// triangle. The mesh is copied.
    explicit MeshSdf(TriMesh mesh, const WindingNumberSettings& winding = {});
    ~MeshSdf() override;
    MeshSdf(const MeshSdf&) = delete;
    MeshSdf& operator=(const MeshSdf&) = delete;

    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    /// The mesh's bounding box.
    BBox3f wsBounds() const override;
    std::string describe() const override;

    const TriMesh& mesh() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace sdfcloth
