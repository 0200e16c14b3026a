// Exact point-to-mesh distance: a reference for bake accuracy, independent of OpenVDB.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <cstdint>
#include <limits>
#include <memory>

namespace sdfcloth {

/// Squared distance from p to triangle (a, b, c); the closest point goes to *closest if given.
/// Handles degenerate (zero-area) triangles.
float pointTriangleDistanceSq(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c,
                              Vec3f* closest = nullptr);

/// An AABB tree over a mesh's triangles answering closest-point queries exactly. Built once,
/// queried from any number of threads.
class MeshDistance {
public:
    struct Hit {
        float distance = std::numeric_limits<float>::infinity(); ///< world units, >= 0
        Vec3f point;                                              ///< closest point on the mesh
        std::uint32_t triangle = std::numeric_limits<std::uint32_t>::max();
    };

    explicit MeshDistance(const TriMesh& mesh);
    ~MeshDistance();
    MeshDistance(MeshDistance&&) noexcept;
    MeshDistance& operator=(MeshDistance&&) noexcept;

    /// The closest point of the mesh to p; Hit{} (infinite distance) when nothing lies within
    /// maxDistance.
    Hit closest(const Vec3f& p,
                float maxDistance = std::numeric_limits<float>::infinity()) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace sdfcloth
