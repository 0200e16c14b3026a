// Mesh validation: what a bake needs to know about a TriMesh before choosing a sign method.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <cstddef>
#include <string>

namespace sdfcloth {

/// What validateMesh() found. Counts, not booleans, so a summary can say how bad it is.
struct MeshReport {
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    // Errors: a mesh with any of these cannot be baked.
    std::size_t nonFiniteVertices = 0;   ///< vertices with a NaN or infinite coordinate
    std::size_t outOfRangeTriangles = 0; ///< triangles with an index >= vertices
    // Warnings: the mesh can be baked, but not every method gives correct signs.
    std::size_t degenerateTriangles = 0; ///< repeated index, a non-finite corner, or area
                                         ///< <= 1e-12 * (bbox diagonal)^2
    // Edge counts are over undirected edges. Triangles with an out-of-range or repeated index
    // take no part in them; zero-area triangles with three distinct corners do.
    std::size_t boundaryEdges = 0;       ///< edges used by exactly one triangle (holes)
    std::size_t nonManifoldEdges = 0;    ///< edges used by three or more triangles
    std::size_t inconsistentEdges = 0;   ///< manifold edges whose two triangles traverse it in
                                         ///< the same direction (flipped orientation)

    bool hasErrors() const { return nonFiniteVertices > 0 || outOfRangeTriangles > 0 || triangles == 0; }
    /// Closed, two-manifold and consistently oriented: flood-fill signs are reliable.
    bool isWatertight() const
    {
        return !hasErrors() && boundaryEdges == 0 && nonManifoldEdges == 0 && inconsistentEdges == 0;
    }
    /// One line per finding, e.g. "223 boundary edges (not watertight)".
    std::string summary() const;
};

/// Counts the problems of a mesh. Never throws; O(T log T) (sorts the 3T edge uses), and the
/// result depends only on the mesh.
MeshReport validateMesh(const TriMesh& mesh);

/// Throws FormatError naming `source` (a file path or a description) and every error in the
/// report, if it has any. Warnings are not errors.
void throwIfInvalid(const MeshReport& report, const std::string& source);

} // namespace sdfcloth
