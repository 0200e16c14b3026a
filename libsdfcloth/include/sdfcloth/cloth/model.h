// The static and dynamic halves of a cloth simulation (after Warp/Newton's Model and State).
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sdfcloth {

/// Undirected edge (a < b) between two vertices.
using Edge = std::array<std::uint32_t, 2>;

/// What makeClothModel made of the parts of a mesh that are legal cloth but not well defined
/// for a solver (zero-area or collapsed triangles, coincident or unused vertices). Nothing here
/// is an error; the counts are for --explain and warnings.
struct ClothDegeneracies {
    /// Triangles with zero area (collinear or coincident corners, area <= 1e-12 * (bbox
    /// diagonal)^2, as validateMesh) or a repeated index: they add no mass and form no hinge.
    std::size_t degenerateTriangles = 0;
    /// Of those, triangles with a repeated vertex index (a, a, b): they add their distinct edge
    /// (so a and b stay joined) but take no part in hinges.
    std::size_t collapsedTriangles = 0;
    std::size_t unusedVertices = 0;   ///< vertices no triangle uses (free particles of floor mass)
    std::size_t flooredMasses = 0;    ///< vertices whose lumped mass was raised to massFloorKg
    float massFloorKg = 0.f;          ///< kg: kMassFloorFraction of the mean positive lumped mass
    /// Edges whose two rest vertices coincide (rest length 0): kept, they hold the two together.
    std::size_t zeroLengthEdges = 0;
    /// Edges with two or more triangles but no hinge because a rest triangle is degenerate (no
    /// normal, so no dihedral angle): fewer than two non-degenerate triangles use the edge, or
    /// the two do but their hinge is (isDegenerateHinge), one is a sliver (quality below
    /// kMinHingeTriangleQuality), or they share the opposite corner.
    std::size_t droppedHinges = 0;
    /// Edges of 3 or more non-degenerate triangles: no hinge (which pair would it be?).
    std::size_t nonManifoldEdges = 0;

    bool any() const
    {
        return degenerateTriangles || unusedVertices || flooredMasses || zeroLengthEdges || droppedHinges ||
               nonManifoldEdges;
    }
    /// One line, e.g. "degenerate cloth: 2 zero-area triangles (1 collapsed), 1 unused vertex,
    /// 3 masses raised to the floor 1.2e-05 kg, 1 zero-length edge, 2 hinges dropped"; empty
    /// when any() is false.
    std::string summary() const;
};

/// A vertex's lumped mass is at least this fraction of the mesh's mean positive lumped mass, so
/// a vertex of only zero-area or sliver triangles (or of none) has a finite inverse mass within
/// 1/kMassFloorFraction of its neighbours' instead of an infinite one.
constexpr float kMassFloorFraction = 0.01f;

/// A hinge is only built over two rest triangles of at least this quality, 4 sqrt(3) area /
/// (sum of squared edge lengths) (1: equilateral; about 1.7 x height / base for a sliver, so
/// 0.01 is a height below about 1/170 of the base). A thinner triangle's normal turns by O(1)
/// when its corners move by its height, which one XPBD iteration of the other constraints does
/// every substep; a sliver's hinge would then inject energy instead of resisting bending.
constexpr double kMinHingeTriangleQuality = 0.01;

/// What does not change during a simulation: topology, rest shape, masses. Built once.
/// Constraints and colliders are owned by the effects a scene asks for (sim/effect.h).
struct ClothModel {
    TriMesh rest;                ///< rest positions (V, 3) in metres, triangles (T, 3)
    std::vector<float> mass;     ///< (V) kg, lumped: a third of each adjacent triangle's mass,
                                 ///< at least the floor (ClothDegeneracies::massFloorKg), plus
                                 ///< any point masses (addPointMass)
    std::vector<float> invMass;  ///< (V) 1/kg; 0 for vertices the solver must not move
                                 ///< (pinned or kinematic)
    std::vector<Edge> edges;     ///< (E, 2) unique undirected edges, sorted, deterministic
    /// Triangles sharing each interior edge: (E_interior, 4) vertex indices (a, b, c, d) with
    /// a-b the shared edge and c, d the opposite corners; for bending.
    std::vector<std::array<std::uint32_t, 4>> hinges;
    /// Rows x columns of vertices when the cloth is a generated rectangle grid (for shear
    /// constraints on the quads' diagonals); 0 x 0 for arbitrary meshes.
    int gridRows = 0, gridColumns = 0;
    ClothDegeneracies degeneracies; ///< what the builder dropped or floored, for --explain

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
/// Degenerate parts are legal and never throw (see ClothDegeneracies for what is done with
/// each): every vertex gets a finite, positive mass, every edge joins two distinct vertices and
/// every hinge has two non-degenerate rest triangles. Throws ValueError for density <= 0 and
/// FormatError for what is truly invalid (validateMesh errors: no triangles, an index out of
/// range, a non-finite coordinate).
ClothModel makeClothModel(TriMesh mesh, float densityKgPerM2);

/// Adds `kg` (> 0, finite) to the mass of each of `vertices` (so a list of 3 adds 3 * kg in
/// all), e.g. a button or a weight sewn to the cloth. A vertex with inverse mass 0 (pinned)
/// stays at 0; the others get 1 / mass. Throws ValueError for kg <= 0 or an index out of range.
void addPointMass(ClothModel& model, const std::vector<std::uint32_t>& vertices, float kg);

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
