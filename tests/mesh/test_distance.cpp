// Exact point-triangle and point-mesh distance against brute force: dense sampling of each
// triangle, and a scan over all triangles of a mesh.
#include <sdfcloth/mesh/distance.h>

#include "util/test_meshes.h"
#include "util/test_paths.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace sdfcloth;

namespace {





double distD(const Vec3f& a, const Vec3f& b)
{
    const double dx = double(a.x) - b.x, dy = double(a.y) - b.y, dz = double(a.z) - b.z;
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Which of the 7 Voronoi regions a closest point q of triangle (a, b, c) lies in, from its
/// barycentrics: 0,1,2 = vertex A,B,C; 3 = edge AB, 4 = edge BC, 5 = edge CA; 6 = face.
int regionOf(const Vec3f& q, const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    // Barycentrics by areas (q lies in the plane up to rounding).
    const Vec3f n = cross(b - a, c - a);
    const double nn = dot(n, n);
    const double u = dot(cross(c - b, q - b), n) / nn; // weight of A
    const double v = dot(cross(a - c, q - c), n) / nn; // weight of B
    const double w = 1. - u - v;                       // weight of C
    const double eps = 1e-5;
    const bool zu = std::abs(u) < eps, zv = std::abs(v) < eps, zw = std::abs(w) < eps;
    if (zv && zw) return 0;
    if (zu && zw) return 1;
    if (zu && zv) return 2;
    if (zw) return 3;
    if (zu) return 4;
    if (zv) return 5;
    return 6;
}

/// Min distance from p to ~100k points of the barycentric grid of step 1/N over the triangle
/// (all of its convex hull, so degenerate triangles too).
double sampledDistance(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c, int N)
{
    double best = INFINITY;
    for (int i = 0; i <= N; ++i)
        for (int j = 0; i + j <= N; ++j) {
            const double u = double(i) / N, v = double(j) / N;
            const double x = a.x + u * (double(b.x) - a.x) + v * (double(c.x) - a.x);
            const double y = a.y + u * (double(b.y) - a.y) + v * (double(c.y) - a.y);
            const double z = a.z + u * (double(b.z) - a.z) + v * (double(c.z) - a.z);
            const double dx = x - p.x, dy = y - p.y, dz = z - p.z;
            best = std::min(best, dx * dx + dy * dy + dz * dz);
        }
    return std::sqrt(best);
}

} // namespace

// ---- point-triangle ---------------------------------------------------------------------

TEST(PointTriangleDistance, HandPickedPointInEveryRegion)
{
    const Vec3f a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
    struct Case { Vec3f p, q; float d2; int region; };
    const Case cases[] = {
        {{-1, -1, 1}, {0, 0, 0}, 3.f, 0},         // vertex A
        {{2, -1, 0}, {1, 0, 0}, 2.f, 1},          // vertex B
        {{-1, 2, 0}, {0, 1, 0}, 2.f, 2},          // vertex C
        {{0.5f, -1, 2}, {0.5f, 0, 0}, 5.f, 3},    // edge AB
        {{1, 1, 1}, {0.5f, 0.5f, 0}, 1.5f, 4},    // edge BC
        {{-1, 0.5f, 0}, {0, 0.5f, 0}, 1.f, 5},    // edge CA
        {{0.2f, 0.3f, -2}, {0.2f, 0.3f, 0}, 4.f, 6}, // face, below
        {{0.2f, 0.3f, 0}, {0.2f, 0.3f, 0}, 0.f, 6},  // on the face
    };
    for (const Case& k : cases) {
        Vec3f q;
        const float d2 = pointTriangleDistanceSq(k.p, a, b, c, &q);
        EXPECT_NEAR(d2, k.d2, 1e-6f) << "region " << k.region;
        EXPECT_NEAR(q.x, k.q.x, 1e-6f);
        EXPECT_NEAR(q.y, k.q.y, 1e-6f);
        EXPECT_NEAR(q.z, k.q.z, 1e-6f);
        EXPECT_EQ(regionOf(q, a, b, c), k.region);
        // The answer must not depend on which corner is called a.
        EXPECT_NEAR(pointTriangleDistanceSq(k.p, b, c, a), k.d2, 1e-6f);
        EXPECT_NEAR(pointTriangleDistanceSq(k.p, c, a, b), k.d2, 1e-6f);
        EXPECT_NEAR(pointTriangleDistanceSq(k.p, a, c, b), k.d2, 1e-6f);
    }
}

TEST(PointTriangleDistance, DegenerateTrianglesUseTheirSegments)
{
    Vec3f q;
    // Collinear, c beyond b.
    EXPECT_NEAR(pointTriangleDistanceSq({1, 1, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, &q), 1.f, 1e-6f);
    EXPECT_NEAR(q.x, 1.f, 1e-6f);
    EXPECT_NEAR(pointTriangleDistanceSq({3, 1, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, &q), 2.f, 1e-6f);
    EXPECT_NEAR(q.x, 2.f, 1e-6f);
    // Collinear with a in the middle: the hull is [-1, 1].
    EXPECT_NEAR(pointTriangleDistanceSq({-0.5f, 0, 2}, {0, 0, 0}, {1, 0, 0}, {-1, 0, 0}, &q), 4.f, 1e-6f);
    EXPECT_NEAR(q.x, -0.5f, 1e-6f);
    // Two coincident corners: a segment.
    EXPECT_NEAR(pointTriangleDistanceSq({0.5f, 3, 4}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}, &q), 25.f, 1e-5f);
    EXPECT_NEAR(q.x, 0.5f, 1e-6f);
    // All coincident: a point.
    EXPECT_NEAR(pointTriangleDistanceSq({1, 2, 2}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, &q), 9.f, 1e-6f);
    EXPECT_EQ(q, Vec3f(0, 0, 0));
}

TEST(PointTriangleDistance, MatchesDenseSampling)
{
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> u(-1.f, 1.f), u01(0.f, 1.f);
    auto rnd = [&] { return Vec3f{u(rng), u(rng), u(rng)}; };
    // A random rigid frame so that special triangles are not axis-aligned.
    auto frame = [&](Vec3f p) {
        const Vec3f e0 = normalizedOrZero(rnd());
        const Vec3f e1 = normalizedOrZero(cross(e0, rnd()));
        const Vec3f e2 = cross(e0, e1);
        return e0 * p.x + e1 * p.y + e2 * p.z;
    };

    constexpr int kTriangles = 48, kPoints = 24, kGrid = 446; // 446: ~100k samples
    int regionHits[7] = {};
    int degenerate = 0;
    for (int t = 0; t < kTriangles; ++t) {
        Vec3f a, b, c;
        const Vec3f o = rnd();
        switch (t % 6) {
        case 0: a = rnd(); b = rnd(); c = rnd(); break; // generic
        case 1: // obtuse at c (angle > 120 degrees)
            a = o + frame({0, 0, 0}); b = o + frame({1.5f, 0, 0});
            c = o + frame({0.3f + 0.9f * u01(rng), 0.05f + 0.3f * u01(rng), 0});
            break;
        case 2: // needle: one short edge
            a = o; b = o + frame({1.2f, 0, 0}); c = o + frame({1e-3f, 2e-3f, 0}); break;
        case 3: // collinear
            a = o; b = o + frame({1, 0, 0}); c = o + frame({-0.7f + 2.f * u01(rng), 0, 0});
            ++degenerate; break;
        case 4: // two corners coincide
            a = o; b = o + frame({0.8f, 0.3f, 0}); c = a; ++degenerate; break;
        default: // a single point
            a = b = c = o; ++degenerate; break;
        }
        const float L = std::max({length(b - a), length(c - a), length(c - b), 1e-3f});
        const Vec3f centroid = (a + b + c) / 3.f;
        const Vec3f n = normalizedOrZero(cross(b - a, c - a));
        for (int k = 0; k < kPoints; ++k) {
            Vec3f p;
            if (k % 3 == 0 && n != Vec3f{}) {
                // Close to the plane, over or just outside the triangle: face and edge regions.
                const float s = u01(rng), r = u01(rng) * (1.f - s);
                p = a + (b - a) * (1.4f * s - 0.2f) + (c - a) * (1.4f * r - 0.2f) + n * (0.2f * L * u(rng));
            } else {
                p = centroid + rnd() * (1.5f * L);
            }
            Vec3f q;
            const float d2 = pointTriangleDistanceSq(p, a, b, c, &q);
            ASSERT_TRUE(std::isfinite(d2));
            const double exact = std::sqrt(double(d2));
            const double sampled = sampledDistance(p, a, b, c, kGrid);
            const double resolution = (length(b - a) + length(c - a)) / kGrid;
            const double tol = 1e-6 * (L + exact);
            // No point of the triangle is closer than the exact answer ...
            EXPECT_GE(sampled, exact - tol) << "triangle " << t << " point " << k;
            // ... and the nearest sample is within the grid spacing of it.
            EXPECT_LE(sampled, exact + resolution + tol) << "triangle " << t << " point " << k;
            // The returned point is at the returned distance and on the triangle.
            EXPECT_NEAR(distD(p, q), exact, tol);
            EXPECT_LE(sampledDistance(q, a, b, c, 64), (length(b - a) + length(c - a)) / 64 + tol);
            if (n != Vec3f{} && length(cross(b - a, c - a)) > 1e-4f * L * L) ++regionHits[regionOf(q, a, b, c)];
        }
    }
    EXPECT_GT(degenerate, 0);
    for (int r = 0; r < 7; ++r) EXPECT_GE(regionHits[r], 5) << "Voronoi region " << r << " not exercised";
}

// ---- MeshDistance -----------------------------------------------------------------------

namespace {

/// Brute force over every triangle: (distance, triangle).
std::pair<double, std::uint32_t> bruteForce(const TriMesh& m, const Vec3f& p)
{
    double best = INFINITY;
    std::uint32_t id = ~0u;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const Tri& tri = m.triangles[t];
        const double d2 = pointTriangleDistanceSq(p, m.positions[tri[0]], m.positions[tri[1]],
                                                  m.positions[tri[2]]);
        if (d2 < best) { best = d2; id = std::uint32_t(t); }
    }
    return {std::sqrt(best), id};
}

std::vector<Vec3f> randomPoints(const BBox3f& box, float enlarge, std::size_t n, unsigned seed)
{
    const Vec3f c = box.center(), h = box.extent() * (0.5f * (1.f + enlarge));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    std::vector<Vec3f> pts(n);
    for (Vec3f& p : pts) p = c + Vec3f{u(rng) * h.x, u(rng) * h.y, u(rng) * h.z};
    return pts;
}

/// MeshDistance against brute force at 1,000 points of the bbox enlarged by 50%.
void checkAgainstBruteForce(const TriMesh& mesh)
{
    const MeshDistance md(mesh);
    const BBox3f box = mesh.bounds();
    const double diag = length(box.extent());
    const std::vector<Vec3f> pts = randomPoints(box, 0.5f, 1000, 77u);
    std::vector<std::pair<double, std::uint32_t>> brute(pts.size());
    tbb::parallel_for(std::size_t(0), pts.size(), [&](std::size_t i) { brute[i] = bruteForce(mesh, pts[i]); });
    double maxRel = 0.;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const Vec3f& p = pts[i];
        const double ref = brute[i].first;
        const MeshDistance::Hit h = md.closest(p);
        ASSERT_LT(h.triangle, mesh.triangleCount());
        const double tol = 1e-6 * ref + 1e-7 * diag;
        EXPECT_NEAR(h.distance, ref, tol) << "point " << i;
        maxRel = std::max(maxRel, std::abs(h.distance - ref) / std::max(ref, 1e-30));
        // The hit is self-consistent: its point is on its triangle, at its distance.
        const Tri& t = mesh.triangles[h.triangle];
        const float d2 = pointTriangleDistanceSq(p, mesh.positions[t[0]], mesh.positions[t[1]],
                                                 mesh.positions[t[2]]);
        EXPECT_NEAR(std::sqrt(double(d2)), ref, tol);
        EXPECT_NEAR(distD(p, h.point), ref, tol + 1e-6 * diag);

        // maxDistance: nothing within half the distance; the same answer with a little slack.
        const MeshDistance::Hit none = md.closest(p, float(0.5 * ref));
        EXPECT_EQ(none.distance, INFINITY);
        EXPECT_EQ(none.triangle, std::numeric_limits<std::uint32_t>::max());
        const MeshDistance::Hit some = md.closest(p, float(ref * 1.001 + 1e-6 * diag));
        EXPECT_NEAR(some.distance, ref, tol);
    }
    std::cout << "[distance] " << mesh.triangleCount() << " tris: max relative |tree - brute| "
              << maxRel << "\n";
}

} // namespace

TEST(MeshDistance, SphereMatchesBruteForce)
{
    checkAgainstBruteForce(test::makeUVSphere(64, 32, 1.5f, {0.2f, -0.3f, 0.4f}));
}

TEST(MeshDistance, EmptyAndFarAndInvalid)
{
    EXPECT_EQ(MeshDistance(TriMesh{}).closest({0, 0, 0}).distance, INFINITY);

    // Invalid triangles first, so that valid ids are offset: ids must be the mesh's own.
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {NAN, 0, 0}};
    m.triangles = {{0, 1, 99}, {0, 1, 3}, {0, 1, 2}};
    const MeshDistance md(m);
    const MeshDistance::Hit h = md.closest({0.25f, 0.25f, 2.f});
    EXPECT_EQ(h.triangle, 2u);
    EXPECT_NEAR(h.distance, 2.f, 1e-6f);
    EXPECT_NEAR(h.point.x, 0.25f, 1e-6f);
    EXPECT_NEAR(h.point.y, 0.25f, 1e-6f);
    EXPECT_NEAR(h.point.z, 0.f, 1e-6f);

    // Far away with a small search radius: nothing; a point on the mesh with radius 0: itself.
    EXPECT_EQ(md.closest({100, 0, 0}, 1.f).distance, INFINITY);
    EXPECT_NEAR(md.closest({100, 0, 0}).distance, 99.f, 1e-4f);
    const MeshDistance::Hit on = md.closest({0.5f, 0.f, 0.f}, 0.f);
    EXPECT_EQ(on.distance, 0.f);
    EXPECT_EQ(on.triangle, 2u);
    EXPECT_EQ(md.closest({0, 0, 0}, -1.f).distance, INFINITY);
    EXPECT_EQ(md.closest({NAN, 0, 0}).distance, INFINITY);
}

TEST(MeshDistance, ConcurrentQueriesMatchSerial)
{
    const TriMesh mesh = test::makeUVSphere(96, 48);
    const MeshDistance md(mesh);
    const std::vector<Vec3f> pts = randomPoints(mesh.bounds(), 1.f, 20000, 5u);
    std::vector<MeshDistance::Hit> par(pts.size());
    tbb::parallel_for(std::size_t(0), pts.size(), [&](std::size_t i) { par[i] = md.closest(pts[i]); });
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const MeshDistance::Hit s = md.closest(pts[i]);
        ASSERT_EQ(s.distance, par[i].distance);
        ASSERT_EQ(s.triangle, par[i].triangle);
    }
    // Moving keeps the tree.
    MeshDistance copy(test::makeUVSphere(8, 4));
    copy = MeshDistance(mesh);
    EXPECT_EQ(copy.closest(pts[0]).distance, par[0].distance);
}

TEST(MeshDistanceShared, StanfordBunnyMatchesBruteForce)
{
    SDFCLOTH_REQUIRE_SHARED();
    const TriMesh mesh = test::readObjPlain(test::sharedMesh("stanford-bunny.obj"));
    ASSERT_EQ(mesh.triangleCount(), 69451u);
    checkAgainstBruteForce(mesh);
}
