// validateMesh() on hand-built meshes whose every count is known by construction.
#include <sdfcloth/mesh/tri_mesh.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace sdfcloth;

namespace {

/// Regular-ish tetrahedron, all four faces counter-clockwise seen from outside.
TriMesh tetrahedron()
{
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    return m;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

} // namespace

TEST(ValidateMesh, ClosedTetrahedronIsWatertight)
{
    const MeshReport r = validateMesh(tetrahedron());
    EXPECT_EQ(r.vertices, 4u);
    EXPECT_EQ(r.triangles, 4u);
    EXPECT_EQ(r.nonFiniteVertices, 0u);
    EXPECT_EQ(r.outOfRangeTriangles, 0u);
    EXPECT_EQ(r.degenerateTriangles, 0u);
    EXPECT_EQ(r.boundaryEdges, 0u);
    EXPECT_EQ(r.nonManifoldEdges, 0u);
    EXPECT_EQ(r.inconsistentEdges, 0u);
    EXPECT_FALSE(r.hasErrors());
    EXPECT_TRUE(r.isWatertight());
    EXPECT_EQ(r.summary(), "4 triangles, 4 vertices\nwatertight (closed, manifold, consistently oriented)");
    EXPECT_NO_THROW(throwIfInvalid(r, "tet"));
}

TEST(ValidateMesh, MissingFaceLeavesThreeBoundaryEdges)
{
    TriMesh m = tetrahedron();
    m.triangles.pop_back();
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.boundaryEdges, 3u);
    EXPECT_EQ(r.nonManifoldEdges, 0u);
    EXPECT_EQ(r.inconsistentEdges, 0u);
    EXPECT_FALSE(r.hasErrors());
    EXPECT_FALSE(r.isWatertight());
    EXPECT_TRUE(contains(r.summary(), "3 boundary edges (not watertight)")) << r.summary();
    EXPECT_FALSE(contains(r.summary(), "watertight (")) << r.summary();
}

TEST(ValidateMesh, FlippedFaceMakesItsThreeEdgesInconsistent)
{
    TriMesh m = tetrahedron();
    std::swap(m.triangles[3][1], m.triangles[3][2]);
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.inconsistentEdges, 3u);
    EXPECT_EQ(r.boundaryEdges, 0u);
    EXPECT_EQ(r.nonManifoldEdges, 0u);
    EXPECT_FALSE(r.isWatertight());
    EXPECT_TRUE(contains(r.summary(), "3 inconsistently oriented edges")) << r.summary();
}

TEST(ValidateMesh, FinOfThreeTrianglesIsNonManifold)
{
    // Three triangles hinged on edge 0-1; every other edge is used once.
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0}, {0.5f, 0, 1}};
    m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.nonManifoldEdges, 1u);
    EXPECT_EQ(r.boundaryEdges, 6u);
    EXPECT_EQ(r.inconsistentEdges, 0u); // only manifold edges can be inconsistent
    EXPECT_FALSE(r.hasErrors());
    EXPECT_TRUE(contains(r.summary(), "1 non-manifold edge (")) << r.summary();
}

TEST(ValidateMesh, NonFiniteVertexIsAnErrorNamingTheSource)
{
    TriMesh m = tetrahedron();
    m.positions[3].z = std::numeric_limits<float>::quiet_NaN();
    m.positions.push_back({std::numeric_limits<float>::infinity(), 0, 0}); // unused, still counted
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.nonFiniteVertices, 2u);
    EXPECT_EQ(r.degenerateTriangles, 3u); // the three triangles touching vertex 3
    EXPECT_TRUE(r.hasErrors());
    EXPECT_FALSE(r.isWatertight());
    EXPECT_TRUE(contains(r.summary(), "2 vertices with non-finite coordinates (error)")) << r.summary();
    try {
        throwIfInvalid(r, "/some/mesh.obj");
        FAIL() << "expected FormatError";
    } catch (const FormatError& e) {
        EXPECT_EQ(std::string(e.what()), "/some/mesh.obj: 2 vertices with non-finite coordinates");
    }
    // The bounding box ignores them.
    const BBox3f b = m.bounds();
    EXPECT_EQ(b.min, Vec3f(0, 0, 0));
    EXPECT_EQ(b.max, Vec3f(1, 1, 0));
}

TEST(ValidateMesh, OutOfRangeIndexIsAnErrorAndSkippedForEdges)
{
    TriMesh m = tetrahedron();
    m.triangles.push_back({0, 1, 4});
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.outOfRangeTriangles, 1u);
    // The bad triangle's edges are not counted, so the rest is still closed.
    EXPECT_EQ(r.boundaryEdges, 0u);
    EXPECT_EQ(r.nonManifoldEdges, 0u);
    EXPECT_TRUE(r.hasErrors());
    EXPECT_FALSE(r.isWatertight());
    try {
        throwIfInvalid(r, "cloth");
        FAIL() << "expected FormatError";
    } catch (const FormatError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cloth: 1 triangle with vertex indices out of range (mesh has 4 vertices)");
    }
}

TEST(ValidateMesh, AllErrorsAreNamedTogether)
{
    TriMesh m = tetrahedron();
    m.positions[0].x = -std::numeric_limits<float>::infinity();
    m.triangles.push_back({9, 9, 9});
    try {
        throwIfInvalid(validateMesh(m), "m");
        FAIL() << "expected FormatError";
    } catch (const FormatError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "m: 1 vertex with non-finite coordinates; 1 triangle with vertex indices out of "
                  "range (mesh has 4 vertices)");
    }
}

TEST(ValidateMesh, EmptyMeshIsAnError)
{
    const MeshReport r = validateMesh(TriMesh{});
    EXPECT_EQ(r.triangles, 0u);
    EXPECT_TRUE(r.hasErrors());
    EXPECT_FALSE(r.isWatertight());
    EXPECT_EQ(r.summary(), "0 triangles, 0 vertices\nno triangles (error)");
    EXPECT_THROW(throwIfInvalid(r, "empty"), FormatError);
    EXPECT_TRUE(TriMesh{}.bounds().empty());
}

TEST(ValidateMesh, DegenerateTriangles)
{
    // Repeated index, exactly collinear corners, and a sliver far below 1e-12 of the bbox
    // diagonal squared (diagonal^2 = 3e6 here, so the limit is an area of 3e-6).
    TriMesh m = tetrahedron();
    for (Vec3f& p : m.positions) p *= 1000.f;
    m.positions.push_back({500, 0, 0});   // 4: on edge 0-1
    m.positions.push_back({0, 0, 1e-9f}); // 5: next to vertex 0
    const std::size_t good = m.triangles.size();
    m.triangles.push_back({0, 0, 2});
    m.triangles.push_back({0, 4, 1});
    m.triangles.push_back({0, 1, 5});
    // A thin but real triangle stays good: 1 unit high in a 1000-unit mesh.
    m.positions.push_back({0, 1, 0});
    m.triangles.push_back({0, 1, 6});
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.degenerateTriangles, 3u);
    EXPECT_FALSE(r.hasErrors()); // a warning, not an error
    EXPECT_EQ(r.triangles, good + 4);
    EXPECT_TRUE(contains(r.summary(), "3 degenerate triangles")) << r.summary();
}

TEST(ValidateMesh, CollapsedTriangleDoesNotTouchEdgeCounts)
{
    // (0,0,1) would add edges 0-1 and 1-0; counting them would make edge 0-1 non-manifold.
    TriMesh m = tetrahedron();
    m.triangles.push_back({0, 0, 1});
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.degenerateTriangles, 1u);
    EXPECT_EQ(r.nonManifoldEdges, 0u);
    EXPECT_EQ(r.boundaryEdges, 0u);
    EXPECT_EQ(r.inconsistentEdges, 0u);
}

TEST(ValidateMesh, TwoClosedCopiesAndAnOpenStripCountIndependently)
{
    // Edge counting must not mix up edges of different vertices (64-bit keys, sorted groups).
    TriMesh m = tetrahedron();
    const TriMesh t = tetrahedron();
    for (const Vec3f& p : t.positions) m.positions.push_back(p + Vec3f(5, 0, 0));
    for (const Tri& tri : t.triangles) m.triangles.push_back({tri[0] + 4, tri[1] + 4, tri[2] + 4});
    // A strip of two triangles on new vertices: 5 edges, the shared diagonal is interior.
    const std::uint32_t b = std::uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), {{0, 0, 9}, {1, 0, 9}, {1, 1, 9}, {0, 1, 9}});
    m.triangles.push_back({b, b + 1, b + 2});
    m.triangles.push_back({b, b + 2, b + 3});
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.boundaryEdges, 4u);
    EXPECT_EQ(r.nonManifoldEdges, 0u);
    EXPECT_EQ(r.inconsistentEdges, 0u);
    EXPECT_EQ(r.degenerateTriangles, 0u);
}
