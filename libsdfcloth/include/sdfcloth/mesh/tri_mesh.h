// TriMesh: the plain triangle mesh every module passes around.
#pragma once

#include <sdfcloth/util/vec.h>

#include <string>
#include <vector>

namespace sdfcloth {

/// An indexed triangle soup in world units.
///   positions: (V, 3) float, one entry per vertex;
///   triangles: (T, 3) uint32, indices into positions, counter-clockwise seen from outside.
/// Nothing here is guaranteed valid: run validateMesh() (sdfcloth/mesh/validate.h) to find out.
struct TriMesh {
    std::vector<Vec3f> positions;
    std::vector<Tri> triangles;

    std::size_t vertexCount() const { return positions.size(); }
    std::size_t triangleCount() const { return triangles.size(); }
    /// Bounding box of all positions (finite ones only); empty for an empty mesh.
    BBox3f bounds() const;
};

} // namespace sdfcloth
