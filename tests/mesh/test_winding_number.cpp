// Generalized winding numbers: the exact solid-angle sum against closed-form answers, and the
// fast (Barill et al. 2018) tree approximation against the exact sum.
#include <sdfcloth/mesh/distance.h>
#include <sdfcloth/mesh/winding_number.h>

#include "util/test_meshes.h"
#include "util/test_paths.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace sdfcloth;

namespace {




TriMesh flipped(TriMesh m)
{
    for (Tri& t : m.triangles) std::swap(t[1], t[2]);
    return m;
}

/// Signed volume (positive for a closed outward mesh): guards the builders' orientation.
double signedVolume(const TriMesh& m)
{
    double v = 0.;
    for (const Tri& t : m.triangles) {
        const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        v += double(dot(a, cross(b, c))) / 6.;
    }
    return v;
}



std::vector<Vec3f> randomPointsInBox(const BBox3f& box, double enlarge, std::size_t n, unsigned seed)
{
    const Vec3f c = box.center(), h = box.extent() * float(0.5 * (1. + enlarge));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    std::vector<Vec3f> pts(n);
    for (Vec3f& p : pts) p = c + Vec3f{u(rng) * h.x, u(rng) * h.y, u(rng) * h.z};
    return pts;
}

struct Comparison {
    double maxErr = 0., rmsErr = 0.;       // all points
    double maxErrFar = 0., rmsErrFar = 0.; // points farther than 1% of the diagonal from the mesh
    std::size_t far = 0;
    double signAgreement = 0.;             // fraction with the same sign of (w - 0.5)
    double exactUsPerQuery = 0., fastUsPerQuery = 0., buildMs = 0.;
};

/// Fast vs exact at 2,000 random points of the bbox enlarged by 10% (both timed serially).
Comparison compare(const TriMesh& mesh, const std::string& name, const WindingNumberSettings& s = {},
                   bool print = true)
{
    const BBox3f box = mesh.bounds();
    const float diag = length(box.extent());
    const std::vector<Vec3f> pts = randomPointsInBox(box, 0.1, 2000, 1234u);

    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    const FastWindingNumber fwn(mesh, s);
    auto t1 = Clock::now();
    std::vector<float> fast(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) fast[i] = fwn(pts[i]);
    auto t2 = Clock::now();
    std::vector<double> exact(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) exact[i] = exactWindingNumber(mesh, pts[i]);
    auto t3 = Clock::now();

    const MeshDistance dist(mesh);
    Comparison c;
    std::size_t agree = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const double e = std::abs(double(fast[i]) - exact[i]);
        c.maxErr = std::max(c.maxErr, e);
        c.rmsErr += e * e;
        if (dist.closest(pts[i]).distance > 0.01f * diag) {
            ++c.far;
            c.maxErrFar = std::max(c.maxErrFar, e);
            c.rmsErrFar += e * e;
        }
        agree += ((fast[i] > 0.5f) == (exact[i] > 0.5));
    }
    c.rmsErr = std::sqrt(c.rmsErr / double(pts.size()));
    c.rmsErrFar = std::sqrt(c.rmsErrFar / double(std::max<std::size_t>(c.far, 1)));
    c.signAgreement = double(agree) / double(pts.size());
    const auto us = [](auto d) { return std::chrono::duration<double, std::micro>(d).count(); };
    c.buildMs = us(t1 - t0) * 1e-3;
    c.fastUsPerQuery = us(t2 - t1) / double(pts.size());
    c.exactUsPerQuery = us(t3 - t2) / double(pts.size());
    if (print)
        std::cout << "[winding] " << name << " (" << mesh.triangleCount() << " tris, order " << s.order
                  << ", beta " << s.beta << "): max|fast-exact| " << c.maxErr << ", rms " << c.rmsErr
                  << "; beyond 1% diag (" << c.far << " pts): max " << c.maxErrFar << ", rms "
                  << c.rmsErrFar << "; sign agreement " << c.signAgreement * 100 << "%; build "
                  << c.buildMs << " ms, per query fast " << c.fastUsPerQuery << " us, exact "
                  << c.exactUsPerQuery << " us\n";
    return c;
}

} // namespace

// ---- exact ------------------------------------------------------------------------------

TEST(WindingNumberExact, TetrahedronInsideIsOneOutsideIsZero)
{
    const TriMesh tet = test::makeTetrahedron();
    ASSERT_NEAR(signedVolume(tet), 1. / 6., 1e-7);
    EXPECT_NEAR(exactWindingNumber(tet, {0.1f, 0.2f, 0.3f}), 1., 1e-12);
    EXPECT_NEAR(exactWindingNumber(tet, {0.25f, 0.25f, 0.25f}), 1., 1e-12);
    EXPECT_NEAR(exactWindingNumber(tet, {0.01f, 0.01f, 0.97f}), 1., 1e-12);
    EXPECT_NEAR(exactWindingNumber(tet, {0.5f, 0.5f, 0.5f}), 0., 1e-12);
    EXPECT_NEAR(exactWindingNumber(tet, {-0.1f, 0.2f, 0.3f}), 0., 1e-12);
    EXPECT_NEAR(exactWindingNumber(tet, {10.f, -3.f, 7.f}), 0., 1e-12);
}

TEST(WindingNumberExact, ClosedSphereIsOneInsideZeroOutside)
{
    const TriMesh sphere = test::makeUVSphere(48, 24, 2.f, {1.f, -1.f, 0.5f});
    ASSERT_GT(signedVolume(sphere), 0.);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    int inside = 0, outside = 0;
    for (int i = 0; i < 500; ++i) {
        const Vec3f d{u(rng), u(rng), u(rng)};
        const float r = length(d) * 4.f; // 0 .. ~6.9 from the centre
        if (std::abs(r - 2.f) < 0.05f) continue; // skip the shell between facets and sphere
        const Vec3f p = Vec3f{1.f, -1.f, 0.5f} + d * 4.f;
        const double w = exactWindingNumber(sphere, p);
        if (r < 2.f) {
            EXPECT_NEAR(w, 1., 1e-9) << "r=" << r;
            ++inside;
        } else {
            EXPECT_NEAR(w, 0., 1e-9) << "r=" << r;
            ++outside;
        }
    }
    EXPECT_GT(inside, 20);
    EXPECT_GT(outside, 200);
}

TEST(WindingNumberExact, FlippingOrientationNegates)
{
    const TriMesh s = test::makeUVSphere(16, 8, 1.f, {}, /*hemisphere=*/true);
    const TriMesh f = flipped(s);
    for (const Vec3f& p : {Vec3f{0, 0, 0.3f}, Vec3f{0.2f, -0.1f, -0.4f}, Vec3f{3, 1, 2},
                           Vec3f{0, 0, 0}, Vec3f{0.9f, 0.f, 0.2f}}) {
        const double w = exactWindingNumber(s, p);
        EXPECT_NEAR(exactWindingNumber(f, p), -w, 1e-12);
    }
    const TriMesh tet = test::makeTetrahedron();
    EXPECT_NEAR(exactWindingNumber(flipped(tet), {0.2f, 0.2f, 0.2f}), -1., 1e-12);
}

// An open hemisphere of radius R (rim on z = 0) seen from its axis: the winding number is
// continuous through the opening and equals the rim disk's solid angle
// Omega(z) = 2 pi (1 - |z| / sqrt(z^2 + R^2)) over 4 pi below the rim, and 1 - that above it
// (inside the dome). At the rim's centre it is exactly 1/2.
TEST(WindingNumberExact, OpenHemisphereMatchesDiskSolidAngle)
{
    const TriMesh h = test::makeUVSphere(256, 128, 1.f, {}, /*hemisphere=*/true);
    // The facets' projections from the centre tile the upper half of the sphere exactly.
    EXPECT_NEAR(exactWindingNumber(h, {0, 0, 0}), 0.5, 1e-9);
    double prev = -1.;
    for (float z = -3.f; z <= 0.95f; z += 0.05f) {
        const double disk = 0.5 * (1. - std::abs(z) / std::sqrt(double(z) * z + 1.));
        const double expected = z < 0.f ? disk : 1. - disk;
        const double w = exactWindingNumber(h, {0.f, 0.f, z});
        EXPECT_NEAR(w, expected, 2e-4) << "z=" << z; // polygonal rim: ~(pi/256)^2 relative
        EXPECT_GT(w, prev) << "z=" << z;             // strictly increasing up the axis
        EXPECT_GT(w, 0.);
        EXPECT_LT(w, 1.);
        prev = w;
    }
}

TEST(WindingNumberExact, SkipsInvalidTriangles)
{
    TriMesh tet = test::makeTetrahedron();
    tet.positions.push_back({NAN, 0.f, 0.f});
    tet.triangles.push_back({0, 1, 99});   // out of range
    tet.triangles.push_back({0, 1, 4});    // non-finite corner
    const double w = exactWindingNumber(tet, {0.2f, 0.2f, 0.2f});
    EXPECT_TRUE(std::isfinite(w));
    EXPECT_NEAR(w, 1., 1e-12);
    const FastWindingNumber fwn(tet);
    EXPECT_NEAR(fwn({0.2f, 0.2f, 0.2f}), 1.f, 1e-6f);
    EXPECT_NEAR(fwn({2.f, 2.f, 2.f}), 0.f, 1e-6f);
}

// ---- fast -------------------------------------------------------------------------------

TEST(FastWindingNumber, EmptyMeshIsZero)
{
    const FastWindingNumber fwn(TriMesh{});
    EXPECT_EQ(fwn({0, 0, 0}), 0.f);
    const Vec3f p[2] = {{1, 2, 3}, {0, 0, 0}};
    float out[2] = {7.f, 7.f};
    fwn.evaluate(p, out, 2);
    EXPECT_EQ(out[0], 0.f);
    EXPECT_EQ(out[1], 0.f);
}

TEST(FastWindingNumber, SphereMatchesExact)
{
    const TriMesh sphere = test::makeUVSphere(96, 48, 1.f, {0.3f, 0.f, -0.2f});
    const Comparison c = compare(sphere, "uv-sphere");
    EXPECT_LE(c.maxErrFar, 0.01);
    EXPECT_LE(c.rmsErr, 3e-3); // measured 1.6e-3 at beta 2
    EXPECT_GE(c.signAgreement, 0.999);
}

// Each term of the expansion must be right on its own: for a small curved patch of size s at
// distance ~1, the error of order k falls like s^(k+3) against an exact answer ~ s^2, so each
// added order must cut the error by a large factor. A sign or index slip in a coefficient
// leaves that order no better than the one below it.
TEST(FastWindingNumber, EachOrderCutsTheErrorOfASmallPatch)
{
    const Vec3f corners[6] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.7f}, {2, 0, -0.3f}, {2, 1, 0.4f}};
    const float s = 0.01f;
    TriMesh patch;
    for (const Vec3f& c : corners) patch.positions.push_back(c * s);
    patch.triangles = {{0, 1, 2}, {1, 3, 2}, {1, 4, 3}, {4, 5, 3}};
    const Vec3f queries[] = {{0.3f, -0.5f, 0.8f}, {-0.7f, 0.2f, 0.4f}, {0.1f, 0.9f, -0.6f},
                             {0.8f, 0.5f, 0.1f}};
    double err[3] = {};
    for (int order = 0; order <= 2; ++order) {
        WindingNumberSettings st;
        st.order = order;
        st.beta = 1e-3f;    // always expand ...
        st.leafSize = 100;  // ... about one node
        const FastWindingNumber fwn(patch, st);
        for (const Vec3f& q : queries) err[order] += std::abs(fwn(q) - exactWindingNumber(patch, q));
    }
    std::cout << "[winding] patch of size " << s << ": summed |error| order 0 " << err[0] << ", 1 "
              << err[1] << ", 2 " << err[2] << "\n";
    EXPECT_LT(err[1], err[0] / 3.);
    EXPECT_LT(err[2], err[1] / 3.);
}

// On a closed sphere at beta = 2 the full expansion is much better than the dipole alone.
TEST(FastWindingNumber, SecondOrderBeatsLowerOrdersOnASphere)
{
    const TriMesh sphere = test::makeUVSphere(96, 48);
    Comparison c[3];
    for (int order = 0; order <= 2; ++order) {
        WindingNumberSettings s;
        s.order = order;
        c[order] = compare(sphere, "uv-sphere", s);
    }
    EXPECT_LT(c[2].rmsErr, 0.2 * c[0].rmsErr);
    EXPECT_LT(c[2].rmsErr, 0.2 * c[1].rmsErr);
    EXPECT_LT(c[2].maxErr, 0.2 * c[0].maxErr);
}

TEST(FastWindingNumber, LargerBetaIsMoreAccurate)
{
    const TriMesh sphere = test::makeUVSphere(64, 32);
    WindingNumberSettings s;
    s.beta = 1.5f;
    const double loose = compare(sphere, "uv-sphere", s).rmsErr;
    s.beta = 4.f;
    const double tight = compare(sphere, "uv-sphere", s).rmsErr;
    EXPECT_LT(tight, 0.5 * loose);
    // A huge beta never uses the expansion: the answer is the exact sum, to float rounding.
    s.beta = 1e30f;
    EXPECT_LT(compare(sphere, "uv-sphere", s).maxErr, 1e-6);
}

TEST(FastWindingNumber, DeterministicAcrossThreadCounts)
{
    const TriMesh mesh = test::makeUVSphere(128, 64, 1.f, {0.1f, 0.2f, 0.3f});
    const std::vector<Vec3f> pts = randomPointsInBox(mesh.bounds(), 0.1, 5000, 99u);
    auto run = [&](int threads) {
        std::vector<float> out(pts.size());
        tbb::task_arena arena(threads);
        arena.execute([&] {
            WindingNumberSettings s;
            s.leafSize = 4;
            const FastWindingNumber fwn(mesh, s);
            fwn.evaluate(pts.data(), out.data(), pts.size());
        });
        return out;
    };
    const std::vector<float> one = run(1), many = run(std::max(2, tbb::this_task_arena::max_concurrency()));
    EXPECT_EQ(std::memcmp(one.data(), many.data(), one.size() * sizeof(float)), 0);

    // evaluate() is exactly the point-wise operator().
    WindingNumberSettings s;
    s.leafSize = 4;
    FastWindingNumber fwn(mesh, s);
    for (std::size_t i = 0; i < pts.size(); i += 37) EXPECT_EQ(fwn(pts[i]), one[i]);

    // Moving keeps the tree.
    const FastWindingNumber moved = std::move(fwn);
    EXPECT_EQ(moved(pts[0]), one[0]);
}

// ---- shared meshes ----------------------------------------------------------------------

namespace {

TriMesh loadShared(const std::string& name)
{
    const std::string path = test::sharedMesh(name);
    TriMesh m = path.empty() ? TriMesh{} : test::readObjPlain(path);
    return m;
}

} // namespace

TEST(FastWindingNumberShared, StanfordBunny)
{
    SDFCLOTH_REQUIRE_SHARED();
    const TriMesh mesh = loadShared("stanford-bunny.obj");
    ASSERT_EQ(mesh.triangleCount(), 69451u);
    const Comparison c = compare(mesh, "stanford-bunny");
    EXPECT_LE(c.maxErrFar, 0.01);
    EXPECT_GE(c.signAgreement, 0.999);
    std::cout << "[winding] stanford-bunny per query: fast " << c.fastUsPerQuery << " us, exact "
              << c.exactUsPerQuery << " us (x" << c.exactUsPerQuery / c.fastUsPerQuery
              << "), build " << c.buildMs << " ms\n";
    WindingNumberSettings s0;
    s0.order = 0;
    const Comparison c0 = compare(mesh, "stanford-bunny", s0);
    EXPECT_LT(c.rmsErr, c0.rmsErr);
}

TEST(FastWindingNumberShared, Teapot)
{
    SDFCLOTH_REQUIRE_SHARED();
    const TriMesh mesh = loadShared("teapot.obj");
    ASSERT_EQ(mesh.triangleCount(), 6320u);
    const Comparison c = compare(mesh, "teapot");
    EXPECT_LE(c.maxErrFar, 0.01);
    EXPECT_GE(c.signAgreement, 0.999);
}

TEST(FastWindingNumberShared, Suzanne)
{
    SDFCLOTH_REQUIRE_SHARED();
    const TriMesh mesh = loadShared("suzanne.obj");
    ASSERT_EQ(mesh.triangleCount(), 968u);
    const Comparison c = compare(mesh, "suzanne");
    EXPECT_LE(c.maxErrFar, 0.01);
    EXPECT_GE(c.signAgreement, 0.999);
}

namespace {
/// isInside() (cheap pass, then full accuracy near 0.5) must answer exactly like
/// |operator()| > 0.5, including near holes and open edges where the cheap pass defers.
void expectIsInsideMatchesFullEvaluation(const TriMesh& mesh, const char* name)
{
    const FastWindingNumber fwn(mesh);
    const auto pts = randomPointsInBox(mesh.bounds(), 0.1, 20000, 99);
    std::size_t disagree = 0, inside = 0;
    for (const Vec3f& p : pts) {
        const bool full = std::fabs(fwn(p)) > 0.5f;
        disagree += fwn.isInside(p) != full;
        inside += full;
    }
    EXPECT_EQ(disagree, 0u) << name;
    EXPECT_GT(inside, 0u) << name;
}
} // namespace

TEST(FastWindingNumber, IsInsideMatchesFullEvaluationOnAnOpenSphere)
{
    TriMesh open = test::makeUVSphere(48, 24);
    open.triangles.resize(open.triangles.size() - 40); // a hole near one pole
    expectIsInsideMatchesFullEvaluation(open, "open sphere");
}

TEST(FastWindingNumberShared, IsInsideMatchesFullEvaluation)
{
    SDFCLOTH_REQUIRE_SHARED();
    for (const char* name : {"stanford-bunny.obj", "teapot.obj", "suzanne.obj"})
        expectIsInsideMatchesFullEvaluation(loadShared(name), name);
}
