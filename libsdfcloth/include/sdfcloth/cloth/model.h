// The static and dynamic halves of a cloth simulation (after Warp/Newton's Model and State).
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <array>
#include <cstdint>
#include <vector>

namespace sdfcloth {

/// Undirected edge (a < b) between two vertices.
using Edge = std::array<std::uint32_t, 2>;

/// What does not change during a simulation: topology, rest shape, masses. Built once.
/// Constraints and colliders are owned by the effects a scene asks for (sim/effect.h).
struct ClothModel {
    TriMesh rest;                ///< rest positions (V, 3) in metres, triangles (T, 3)
    std::vector<float> mass;     ///< (V) kg, lumped: a third of each adjacent triangle's mass
    std::vector<float> invMass;  ///< (V) 1/kg; 0 for vertices the solver must not move
                                 ///< (pinned or kinematic)
    std::vector<Edge> edges;     ///< (E, 2) unique undirected edges, sorted, deterministic
    /// Triangles sharing each interior edge: (E_interior, 4) vertex indices (a, b, c, d) with
    /// a-b the shared edge and c, d the opposite corners; for bending.
    std::vector<std::array<std::uint32_t, 4>> hinges;
    /// Rows x columns of vertices when the cloth is a generated rectangle grid (for shear
    /// constraints on the quads' diagonals); 0 x 0 for arbitrary meshes.
    int gridRows = 0, gridColumns = 0;

    std::size_t vertexCount() const { return rest.positions.size(); }
};

/// What changes every step, structure of arrays. All (V, 3) in world units.
struct ClothState {
    std::vector<Vec3f> x;     ///< positions, m
    std::vector<Vec3f> v;     ///< velocities, m/s
    std::vector<Vec3f> xPrev; ///< positions at the start of the current substep
    double time = 0.0;        ///< seconds since the start
};

/// Builds masses (areal density in kg/m^2, lumped to vertices), edges and hinges from a mesh.
/// Throws ValueError for density <= 0 or a mesh with errors (validateMesh).
ClothModel makeClothModel(TriMesh mesh, float densityKgPerM2);

/// A state at rest in the model's rest shape.
ClothState makeRestState(const ClothModel& model);

struct RectangleSettings {
    float width = 1.f, height = 1.f; ///< m, along the two in-plane axes
    int columns = 21, rows = 21;     ///< vertices along width and height (>= 2 each)
    Vec3f center{0.f, 1.f, 0.f};     ///< m
    /// In-plane axes: the cloth spans center + s * uAxis * width/2 + t * vAxis * height/2,
    /// s, t in [-1, 1]. Default: horizontal, in the XZ plane, normal +Y.
    Vec3f uAxis{1.f, 0.f, 0.f}, vAxis{0.f, 0.f, -1.f};
};

/// A rows x columns grid of vertices (row-major: vertex r * columns + c) split into two
/// triangles per quad, alternating the diagonal so the cloth has no preferred shear direction.
/// Triangles face uAxis x vAxis.
TriMesh makeRectangleMesh(const RectangleSettings& settings);

/// makeClothModel(makeRectangleMesh(settings), density) with gridRows/gridColumns set.
ClothModel makeRectangleModel(const RectangleSettings& settings, float densityKgPerM2);

} // namespace sdfcloth
