// Degenerate but legal cloth meshes, built in code: each is a 9 x 9 grid over 1 m
// (horizontal, y = 1, vertex r * 9 + c) with one kind of degeneracy added, or a single
// triangle. Shared by the model tests (tests/cloth/test_model.cpp) and the runs that step them
// (tests/sim/test_extreme.cpp).
#pragma once

#include <sdfcloth/cloth/model.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sdfcloth::test {

constexpr int kDegenGrid = 9; ///< vertices per side of the base grid

struct DegenerateMesh {
    std::string name;
    TriMesh mesh;
    std::vector<std::uint32_t> pins; ///< vertices a hanging run holds (the grid's corners)
};

inline TriMesh degenerateBaseGrid()
{
    RectangleSettings r;
    r.columns = r.rows = kDegenGrid;
    return makeRectangleMesh(r);
}

inline std::uint32_t gridVertex(int row, int column) { return std::uint32_t(row * kDegenGrid + column); }

inline std::vector<std::uint32_t> gridCorners()
{
    const int e = kDegenGrid - 1;
    return {gridVertex(0, 0), gridVertex(0, e), gridVertex(e, 0), gridVertex(e, e)};
}

/// Three collinear vertices: a triangle over three consecutive vertices of the first row (a new
/// edge along the line, and two boundary edges made interior by a zero-area neighbour), and one
/// over a boundary edge and a new vertex at its midpoint (a vertex of only a zero-area triangle).
inline DegenerateMesh collinearMesh()
{
    DegenerateMesh d{"collinear", degenerateBaseGrid(), gridCorners()};
    TriMesh& m = d.mesh;
    m.triangles.push_back({gridVertex(0, 2), gridVertex(0, 3), gridVertex(0, 4)});
    const std::uint32_t a = gridVertex(kDegenGrid - 1, 3), b = gridVertex(kDegenGrid - 1, 4);
    const std::uint32_t mid = std::uint32_t(m.positions.size());
    m.positions.push_back((m.positions[a] + m.positions[b]) * 0.5f);
    m.triangles.push_back({b, a, mid});
    return d;
}

/// Two coincident vertices in one triangle: a copy of interior vertex (4, 4) at the same place,
/// in a triangle with the original and a neighbour (a zero-length edge), and a triangle that
/// repeats an index, (v, v, w), over an existing edge.
inline DegenerateMesh coincidentMesh()
{
    DegenerateMesh d{"coincident", degenerateBaseGrid(), gridCorners()};
    TriMesh& m = d.mesh;
    const std::uint32_t v = gridVertex(4, 4), copy = std::uint32_t(m.positions.size());
    m.positions.push_back(m.positions[v]);
    m.triangles.push_back({v, copy, gridVertex(4, 5)});
    m.triangles.push_back({gridVertex(2, 2), gridVertex(2, 2), gridVertex(2, 3)});
    return d;
}

/// Duplicate vertices: column 4 is duplicated and the triangles right of it use the copies (a
/// seam: two cloths touching along a line), and a zero-area triangle joins the two sides at
/// row 4 through two coincident vertices (the original and its copy).
inline DegenerateMesh duplicateMesh()
{
    DegenerateMesh d{"duplicate", degenerateBaseGrid(), gridCorners()};
    TriMesh& m = d.mesh;
    const std::uint32_t first = std::uint32_t(m.positions.size());
    for (int r = 0; r < kDegenGrid; ++r) m.positions.push_back(m.positions[gridVertex(r, 4)]);
    const std::size_t gridTriangles = m.triangles.size();
    for (std::size_t k = 0; k < gridTriangles; ++k) {
        Tri& t = m.triangles[k];
        bool right = false;
        for (std::uint32_t v : t) right = right || int(v % kDegenGrid) > 4;
        if (!right) continue;
        for (std::uint32_t& v : t)
            if (v % kDegenGrid == 4) v = first + v / kDegenGrid;
    }
    m.triangles.push_back({gridVertex(4, 4), first + 4, gridVertex(5, 4)});
    return d;
}

/// Slivers of aspect 1e-4: row 4 moved to 1e-4 of the row spacing from row 3, so the 16
/// triangles between them are 1e-4 as high as they are wide.
inline DegenerateMesh sliverMesh()
{
    DegenerateMesh d{"sliver", degenerateBaseGrid(), gridCorners()};
    TriMesh& m = d.mesh;
    const float spacing = 1.f / float(kDegenGrid - 1);
    for (int c = 0; c < kDegenGrid; ++c)
        m.positions[gridVertex(4, c)].z = m.positions[gridVertex(3, c)].z - 1e-4f * spacing;
    return d;
}

/// One triangle, held at one corner.
inline DegenerateMesh singleTriangleMesh()
{
    DegenerateMesh d{"single_triangle", {}, {0}};
    d.mesh.positions = {{0.f, 1.f, 0.f}, {0.5f, 1.f, 0.f}, {0.f, 1.f, -0.5f}};
    d.mesh.triangles = {{0, 1, 2}};
    return d;
}

/// A vertex no triangle uses (a stray point left in the file), beside the grid.
inline DegenerateMesh unusedVertexMesh()
{
    DegenerateMesh d{"unused_vertex", degenerateBaseGrid(), gridCorners()};
    d.mesh.positions.push_back({0.2f, 1.3f, 0.1f});
    return d;
}

/// All of the above degeneracies in one grid.
inline DegenerateMesh everythingMesh()
{
    DegenerateMesh d = sliverMesh();
    d.name = "everything";
    TriMesh& m = d.mesh;
    m.triangles.push_back({gridVertex(0, 2), gridVertex(0, 3), gridVertex(0, 4)});
    const std::uint32_t copy = std::uint32_t(m.positions.size());
    m.positions.push_back(m.positions[gridVertex(6, 6)]);
    m.triangles.push_back({gridVertex(6, 6), copy, gridVertex(6, 7)});
    m.triangles.push_back({gridVertex(1, 1), gridVertex(1, 2), gridVertex(1, 1)});
    m.positions.push_back({0.2f, 1.3f, 0.1f});
    return d;
}

inline std::vector<DegenerateMesh> allDegenerateMeshes()
{
    return {collinearMesh(), coincidentMesh(), duplicateMesh(), sliverMesh(), singleTriangleMesh(),
            unusedVertexMesh(), everythingMesh()};
}

} // namespace sdfcloth::test
