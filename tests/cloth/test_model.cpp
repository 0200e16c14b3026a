// The model builder on degenerate but legal meshes: zero-area, collapsed and sliver
// triangles, coincident, duplicate and unused vertices, a single triangle. None may throw;
// every mass and inverse mass must be finite and positive, every edge must join two vertices and
// every hinge must have a rest angle, and the model says what it dropped. Only what is truly
// invalid (indices out of range, non-finite coordinates, no triangles) is refused. Plus the
// kernels on the states such meshes produce (zero-length edges, hinges that collapse).
#include "cloth/degenerate_meshes.h"

#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

using namespace sdfcloth;
using namespace sdfcloth::test;

namespace {

constexpr float kDensity = 0.2f; // kg/m^2

double meshArea(const TriMesh& m)
{
    double a = 0.0;
    for (const Tri& t : m.triangles)
        a += 0.5 * double(length(cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]])));
    return a;
}

/// What every model must satisfy, whatever its mesh.
void expectWellDefined(const ClothModel& m, const std::string& name)
{
    SCOPED_TRACE(name);
    const ClothDegeneracies& dg = m.degeneracies;
    ASSERT_EQ(m.mass.size(), m.vertexCount());
    ASSERT_EQ(m.invMass.size(), m.vertexCount());
    EXPECT_GT(dg.massFloorKg, 0.f);
    for (std::size_t i = 0; i < m.vertexCount(); ++i) {
        EXPECT_TRUE(std::isfinite(m.mass[i]) && m.mass[i] > 0.f) << "vertex " << i << " mass " << m.mass[i];
        EXPECT_TRUE(std::isfinite(m.invMass[i]) && m.invMass[i] > 0.f) << "vertex " << i;
        EXPECT_GE(m.mass[i], dg.massFloorKg * (1.f - 1e-6f)) << "vertex " << i;
    }
    std::set<Edge> seen;
    for (const Edge& e : m.edges) {
        EXPECT_LT(e[0], e[1]) << "an edge must join two distinct vertices, sorted";
        EXPECT_TRUE(seen.insert(e).second) << "edge " << e[0] << "-" << e[1] << " twice";
    }
    EXPECT_TRUE(std::is_sorted(m.edges.begin(), m.edges.end()));
    const auto& p = m.rest.positions;
    for (const auto& h : m.hinges) {
        EXPECT_NE(h[2], h[3]);
        EXPECT_FALSE(isDegenerateHinge({p[h[0]], p[h[1]], p[h[2]], p[h[3]]}))
            << "hinge " << h[0] << " " << h[1] << " " << h[2] << " " << h[3] << " has no rest angle";
        EXPECT_TRUE(seen.count({std::min(h[0], h[1]), std::max(h[0], h[1])})) << "hinge edge is not an edge";
    }
    // Mass is conserved up to the floor: the lumped masses sum to density x area, plus at most
    // the floor for every floored vertex.
    double total = 0.0;
    for (float v : m.mass) total += v;
    const double expected = kDensity * meshArea(m.rest);
    EXPECT_GE(total, expected * (1.0 - 1e-5));
    EXPECT_LE(total, expected * (1.0 + 1e-5) + double(dg.flooredMasses) * dg.massFloorKg);
    EXPECT_EQ(dg.summary().empty(), !dg.any());
}

struct Expected {
    std::size_t degenerate, collapsed, unused, floored, zeroLength, dropped, nonManifold, hinges, edges;
};

void expectCounts(const ClothModel& m, const Expected& e, const std::string& name)
{
    SCOPED_TRACE(name);
    const ClothDegeneracies& dg = m.degeneracies;
    EXPECT_EQ(dg.degenerateTriangles, e.degenerate);
    EXPECT_EQ(dg.collapsedTriangles, e.collapsed);
    EXPECT_EQ(dg.unusedVertices, e.unused);
    EXPECT_EQ(dg.flooredMasses, e.floored);
    EXPECT_EQ(dg.zeroLengthEdges, e.zeroLength);
    EXPECT_EQ(dg.droppedHinges, e.dropped);
    EXPECT_EQ(dg.nonManifoldEdges, e.nonManifold);
    EXPECT_EQ(m.hinges.size(), e.hinges);
    EXPECT_EQ(m.edges.size(), e.edges);
}

// A 9 x 9 grid: 72 + 72 horizontal and vertical edges, 64 diagonals; 32 on the boundary.
constexpr std::size_t kGridEdges = 208, kGridHinges = 176;

} // namespace

TEST(ClothModelDegenerate, EveryMeshBuildsWellDefined)
{
    for (const DegenerateMesh& d : allDegenerateMeshes()) {
        ClothModel m;
        ASSERT_NO_THROW(m = makeClothModel(d.mesh, kDensity)) << d.name;
        expectWellDefined(m, d.name);
    }
}

TEST(ClothModelDegenerate, CleanGridReportsNothing)
{
    const ClothModel m = makeClothModel(degenerateBaseGrid(), kDensity);
    expectWellDefined(m, "grid");
    expectCounts(m, {0, 0, 0, 0, 0, 0, 0, kGridHinges, kGridEdges}, "grid");
    EXPECT_FALSE(m.degeneracies.any());
    EXPECT_EQ(m.degeneracies.summary(), "");
}

TEST(ClothModelDegenerate, CollinearTrianglesAddEdgesButNoMassOrHinge)
{
    const DegenerateMesh d = collinearMesh();
    const ClothModel m = makeClothModel(d.mesh, kDensity);
    // Two zero-area triangles; the midpoint vertex is in only one of them, so its mass is the
    // floor; three boundary edges they share get no hinge; new edges: row 0 col 2-4, and the
    // midpoint's two.
    expectCounts(m, {2, 0, 0, 1, 0, 3, 0, kGridHinges, kGridEdges + 3}, d.name);
    const std::uint32_t mid = std::uint32_t(d.mesh.positions.size() - 1);
    EXPECT_FLOAT_EQ(m.mass[mid], m.degeneracies.massFloorKg);
    // The floor is 1% of the mean lumped mass over the vertices that had one.
    double sum = 0.0;
    for (std::uint32_t i = 0; i < mid; ++i) sum += m.mass[i];
    EXPECT_NEAR(m.degeneracies.massFloorKg, kMassFloorFraction * sum / mid, 1e-6 * sum / mid);
    EXPECT_NE(m.degeneracies.summary().find("2 zero-area triangles"), std::string::npos) << m.degeneracies.summary();
    EXPECT_NE(m.degeneracies.summary().find("3 degenerate hinges dropped"), std::string::npos);
}

TEST(ClothModelDegenerate, CoincidentVerticesKeepAZeroLengthEdgeAndTheGoodHinges)
{
    const DegenerateMesh d = coincidentMesh();
    const ClothModel m = makeClothModel(d.mesh, kDensity);
    // The zero-area triangle and the collapsed one lie on interior edges: the two good
    // triangles there keep their hinge (a third, degenerate use does not make it non-manifold).
    expectCounts(m, {2, 1, 0, 1, 1, 0, 0, kGridHinges, kGridEdges + 2}, d.name);
    const std::uint32_t copy = std::uint32_t(d.mesh.positions.size() - 1);
    EXPECT_TRUE(std::binary_search(m.edges.begin(), m.edges.end(), Edge{gridVertex(4, 4), copy}));
    EXPECT_NE(m.degeneracies.summary().find("(1 with a repeated index)"), std::string::npos);
    EXPECT_NE(m.degeneracies.summary().find("1 zero-length edge"), std::string::npos);
}

TEST(ClothModelDegenerate, DuplicateVerticesMakeASeam)
{
    const DegenerateMesh d = duplicateMesh();
    const ClothModel m = makeClothModel(d.mesh, kDensity);
    // The 8 interior edges of column 4 are now two boundary edges each (no hinge); the joining
    // zero-area triangle adds the zero-length edge and one more, and spoils one hinge-to-be.
    expectCounts(m, {1, 0, 0, 0, 1, 1, 0, kGridHinges - 8, kGridEdges + 8 + 2}, d.name);
}

TEST(ClothModelDegenerate, SliversKeepTheirMassAndEdgesButNoHinge)
{
    const DegenerateMesh d = sliverMesh();
    const ClothModel m = makeClothModel(d.mesh, kDensity);
    // Every hinge with a sliver (aspect 1e-4) on either side is dropped: per column of quads
    // between rows 3 and 4, the diagonal and the edges on rows 3 and 4 (8 each), and the 7
    // short edges between neighbouring quads. Slivers have area, so mass and all edges stay.
    expectCounts(m, {0, 0, 0, 0, 0, 8 + 8 + 8 + 7, 0, kGridHinges - 31, kGridEdges}, d.name);
    const auto& p = m.rest.positions;
    for (const auto& h : m.hinges) EXPECT_NEAR(dihedralAngle({p[h[0]], p[h[1]], p[h[2]], p[h[3]]}), 3.14159265f, 1e-3f);
    // A triangle of aspect 1:100 is thin, not a sliver: a grid with one row at 1/100 of the
    // spacing keeps every hinge.
    TriMesh thin = degenerateBaseGrid();
    for (int c = 0; c < kDegenGrid; ++c) thin.positions[gridVertex(4, c)].z = thin.positions[gridVertex(3, c)].z - 0.01f / 8.f;
    EXPECT_EQ(makeClothModel(thin, kDensity).hinges.size(), kGridHinges);
}

TEST(ClothModelDegenerate, SingleTriangleAndUnusedVertex)
{
    const ClothModel one = makeClothModel(singleTriangleMesh().mesh, kDensity);
    expectCounts(one, {0, 0, 0, 0, 0, 0, 0, 0, 3}, "single");
    EXPECT_FLOAT_EQ(one.mass[0], kDensity * 0.125f / 3.f);
    EXPECT_FLOAT_EQ(one.mass[1], one.mass[0]);

    const DegenerateMesh d = unusedVertexMesh();
    const ClothModel m = makeClothModel(d.mesh, kDensity);
    expectCounts(m, {0, 0, 1, 1, 0, 0, 0, kGridHinges, kGridEdges}, d.name);
    // A free particle of the floor mass, not a vertex the solver reads as pinned (w = 0).
    EXPECT_FLOAT_EQ(m.mass.back(), m.degeneracies.massFloorKg);
    EXPECT_GT(m.invMass.back(), 0.f);
}

TEST(ClothModelDegenerate, EverythingAtOnce)
{
    const DegenerateMesh d = everythingMesh();
    const ClothModel m = makeClothModel(d.mesh, kDensity);
    expectCounts(m, {3, 1, 1, 2, 1, 2 + 31, 0, kGridHinges - 31, kGridEdges + 3}, d.name);
}

TEST(ClothModelDegenerate, ZeroAreaEverywhereStillHasMass)
{
    // Every triangle collinear: no lumped mass anywhere; the floor comes from the bounding box.
    TriMesh m;
    m.positions = {{0.f, 0.f, 0.f}, {0.5f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {1.5f, 0.f, 0.f}};
    m.triangles = {{0, 1, 2}, {1, 2, 3}};
    const ClothModel line = makeClothModel(m, kDensity);
    expectWellDefined(line, "line");
    EXPECT_EQ(line.degeneracies.flooredMasses, 4u);
    EXPECT_TRUE(line.hinges.empty());
    // All corners at one point: still finite, positive masses.
    TriMesh point;
    point.positions.assign(3, Vec3f{0.3f, 0.2f, 0.1f});
    point.triangles = {{0, 1, 2}};
    const ClothModel dot = makeClothModel(point, kDensity);
    expectWellDefined(dot, "point");
    EXPECT_EQ(dot.degeneracies.zeroLengthEdges, 3u);
}

TEST(ClothModelInvalid, OutOfRangeNonFiniteAndEmptyAreRefused)
{
    TriMesh bad = singleTriangleMesh().mesh;
    bad.triangles.push_back({0, 1, 7});
    try {
        makeClothModel(bad, kDensity);
        FAIL() << "no error for an index out of range";
    } catch (const FormatError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cloth mesh"), std::string::npos) << msg;
        EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
    }
    TriMesh nan = singleTriangleMesh().mesh;
    nan.positions[1].y = NAN;
    try {
        makeClothModel(nan, kDensity);
        FAIL() << "no error for a NaN coordinate";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
    TriMesh empty;
    empty.positions = {{0.f, 0.f, 0.f}};
    EXPECT_THROW(makeClothModel(empty, kDensity), FormatError);
    EXPECT_THROW(makeClothModel(singleTriangleMesh().mesh, 0.f), ValueError);
}

TEST(ClothModelPointMass, AddsToEachVertexAndKeepsPinsPinned)
{
    ClothModel m = makeClothModel(degenerateBaseGrid(), kDensity);
    const float m0 = m.mass[10], m1 = m.mass[11];
    m.invMass[11] = 0.f; // pinned
    addPointMass(m, {10, 11}, 2.5f);
    EXPECT_FLOAT_EQ(m.mass[10], m0 + 2.5f);
    EXPECT_FLOAT_EQ(m.invMass[10], 1.f / (m0 + 2.5f));
    EXPECT_FLOAT_EQ(m.mass[11], m1 + 2.5f);
    EXPECT_EQ(m.invMass[11], 0.f);
    addPointMass(m, {10}, 1.f); // entries add up
    EXPECT_FLOAT_EQ(m.mass[10], m0 + 3.5f);
    EXPECT_THROW(addPointMass(m, {10}, 0.f), ValueError);
    EXPECT_THROW(addPointMass(m, {10}, NAN), ValueError);
    EXPECT_THROW(addPointMass(m, {std::uint32_t(m.vertexCount())}, 1.f), ValueError);
}

// Kernels on what degenerate meshes produce.

TEST(DegenerateKernels, ZeroLengthEdgeHoldsCoincidentVerticesTogether)
{
    const Vec3f p{0.1f, 0.2f, 0.3f};
    // Coincident and meant to be: nothing to do, and no 0/0.
    const Correction2 rest = distanceCorrection(p, p, 1.f, 1.f, 0.f, 0.f, 1e-3f);
    EXPECT_EQ(rest.dx0, Vec3f{});
    EXPECT_EQ(rest.dx1, Vec3f{});
    // Pulled apart: an inextensible zero-length edge brings both to their mass-weighted middle.
    const Vec3f q = p + Vec3f{0.f, 1e-3f, 0.f};
    const Correction2 c = distanceCorrection(p, q, 1.f, 3.f, 0.f, 0.f, 1e-3f);
    EXPECT_NEAR(length((p + c.dx0) - (q + c.dx1)), 0.f, 1e-9f);
    EXPECT_NEAR(c.dx0.y, 0.25e-3f, 1e-9f);
    // Separated by less than a float's resolution near the origin: finite, and closes the gap.
    const Vec3f r = p + Vec3f{0.f, 0.f, 1e-30f};
    const Correction2 tiny = distanceCorrection(p, r, 1.f, 1.f, 0.f, 0.f, 1e-3f);
    EXPECT_TRUE(isFinite(tiny.dx0) && isFinite(tiny.dx1));
    // A heavy vertex (mass ratio 1e4) moves 1e4 times less than its light neighbour.
    const Correction2 heavy = distanceCorrection(p, q, 1e-4f, 1.f, 0.5e-3f, 0.f, 1e-3f);
    EXPECT_NEAR(length(heavy.dx0) * 1e4f, length(heavy.dx1), 1e-6f * length(heavy.dx1) + 1e-12f);
}

TEST(DegenerateKernels, HingesThatCollapseAtRuntimeGiveZero)
{
    const Vec3f a{0.f, 0.f, 0.f}, b{1.f, 0.f, 0.f}, d{0.5f, 0.f, -1.f};
    const std::array<float, 4> w{1.f, 1.f, 1.f, 1.f};
    // The opposite corner moved onto the edge line, onto a corner, and the edge collapsed.
    for (const std::array<Vec3f, 4>& x : {std::array<Vec3f, 4>{a, b, Vec3f{2.f, 0.f, 0.f}, d},
                                          std::array<Vec3f, 4>{a, b, a, d}, std::array<Vec3f, 4>{a, a, b, d}}) {
        EXPECT_TRUE(isDegenerateHinge(x));
        EXPECT_FLOAT_EQ(dihedralAngle(x), 3.14159265f);
        const Correction4 c = dihedralBendingCorrection(x, w, 2.f, 0.f, 1e-3f);
        for (const Vec3f& v : c.dx) EXPECT_EQ(v, Vec3f{});
        EXPECT_EQ(isometricBendingQ(x), (std::array<float, 10>{}));
    }
}

TEST(DegenerateKernels, SliverHingeStepIsFiniteAndReducesTheAngleError)
{
    // A hinge whose first triangle is 1e-4 as high as its edge is long, bent 0.3 rad from flat.
    const float hgt = 1e-4f;
    std::array<Vec3f, 4> x{Vec3f{0.f, 0.f, 0.f}, Vec3f{1.f, 0.f, 0.f}, Vec3f{0.5f, hgt * std::sin(0.3f), hgt * std::cos(0.3f)},
                           Vec3f{0.5f, 0.f, -1.f}};
    ASSERT_FALSE(isDegenerateHinge(x));
    const float pi = 3.14159265f;
    const float before = std::fabs(dihedralAngle(x) - pi);
    const Correction4 c = dihedralBendingCorrection(x, {1.f, 1.f, 1.f, 1.f}, pi, 0.f, 1e-3f);
    for (int i = 0; i < 4; ++i) {
        ASSERT_TRUE(isFinite(c.dx[i]));
        x[i] += c.dx[i];
    }
    // The step moves the sliver's tip by about its height, not by 1/height.
    EXPECT_LT(length(c.dx[2]), 10.f * hgt);
    EXPECT_LT(std::fabs(dihedralAngle(x) - pi), 0.1f * before);
}

TEST(DegenerateKernels, DistanceWithCarriedMultiplierIsXpbd)
{
    const Vec3f a{0.f, 0.f, 0.f}, b{1.5f, 0.f, 0.f};
    // From lambda = 0 it is the one-iteration kernel, to the bit.
    float lambda = 0.f;
    const Correction2 one = distanceCorrection(a, b, 1.f, 2.f, 1.f, 1e-3f, 0.01f);
    const Correction2 first = distanceCorrection(a, b, 1.f, 2.f, 1.f, 1e-3f, 0.01f, lambda);
    EXPECT_EQ(one.dx0, first.dx0);
    EXPECT_EQ(one.dx1, first.dx1);
    EXPECT_LT(lambda, 0.f); // stretched: a pulling multiplier
    // Iterated, it converges to XPBD's implicit step: C + (alpha / h^2) lambda = 0, with C
    // between 0 (rigid) and the unconstrained 0.5 m.
    const float alpha = 1e-3f, h = 0.01f;
    Vec3f x0 = a, x1 = b;
    lambda = 0.f;
    for (int k = 0; k < 200; ++k) {
        const Correction2 d = distanceCorrection(x0, x1, 1.f, 2.f, 1.f, alpha, h, lambda);
        x0 += d.dx0;
        x1 += d.dx1;
    }
    const double c = double(length(x1 - x0)) - 1.0;
    EXPECT_NEAR(c + double(alpha) / (double(h) * h) * lambda, 0.0, 1e-5);
    EXPECT_GT(c, 0.0);
    EXPECT_LT(c, 0.5);
    // Momentum: the corrections are inverse-mass weighted (w 1 : 2 moves 1 : 2).
    EXPECT_NEAR(length(x0 - a) * 2.f, length(x1 - b), 1e-5f);
}
